"""Expanding a ``kind: system`` file into plant components and bound specifications.

:func:`load_system` reads the system file and every file it references, expands counted
instances (``ugv{i}`` with ``count: n_ugv``), renames each instance's events
``instance.event`` (shared events stay bare), binds each specification's roles to
instances, expands ``role.x`` transitions into one transition per bound instance, takes
event controllability from the plants, and checks policy ids.  Every problem in any of
the files is collected and reported in one :class:`~hshc.model.errors.ModelError`.
"""

from __future__ import annotations

import os
import re
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field, replace
from pathlib import Path
from typing import Any

from hshc.des import Automaton, AutomatonError

from .data import DataLayout
from .errors import Collector, Diagnostic, ModelError, did_you_mean, excerpt
from .models import (
    AutomatonModel,
    HybridAutomatonModel,
    Model,
    PoliciesModel,
    SpecificationModel,
    SystemModel,
    expand_model,
)
from .parse import display_path, parse_model
from .schema import IDENT, SpecBinding, SystemFile
from .yamlio import Positions

__all__ = ["System", "Spec", "load_system", "build_system"]

Scalar = bool | int | float

#: Largest ``count`` of one instance declaration.
MAX_COUNT = 10_000


@dataclass(frozen=True)
class Spec:
    """A specification bound to the team's instances.

    Attributes
    ----------
    name : str
        Name from the system file (e.g. ``H_A1``); also the automaton's name.
    automaton : Automaton
        Over team events (``ugv1.start_mission``), controllability from the plants.
    policies : tuple of str
        Ids of the policies the spec implements.
    source : Path
        The specification file.
    layout : DataLayout or None
        With variables: which location and valuation each state of ``automaton`` is.
    roles : tuple of (str, tuple of str)
        Every role bound to more than one instance (a group, ``all``) and its members:
        a transition on ``role.e`` fires on any member's ``e``.
    """

    name: str
    automaton: Automaton
    policies: tuple[str, ...]
    source: Path
    layout: DataLayout | None = None
    roles: tuple[tuple[str, tuple[str, ...]], ...] = ()


@dataclass(frozen=True)
class System:
    """A team ready for synthesis.

    Attributes
    ----------
    name, mode : str
        System name; synthesis mode ``'modular'`` or ``'monolithic'``.
    components : list of Automaton
        One per instance, named like it (``uav``, ``ugv1``), events renamed
        ``instance.event`` except shared events.
    specs : list of Spec
        Bound specifications, in file order (``for_each`` copies in instance order).
    hybrid : dict of str to HybridAutomatonModel
        Hybrid model of every instance that has one (instance parameter overrides
        applied); its events keep their local names, see ``event_map``.
    policies : dict of str to str
        Policy id -> text.
    parameters : dict
        System parameters after overrides.
    groups : dict of str to tuple of str
        Group name -> instance names (``ugv`` -> ``('ugv1', 'ugv2')``).
    event_map : dict of str to dict of str to str
        Instance -> local event name -> team event name.
    models : dict of str to AutomatonModel
        Instance -> the model it instantiates.
    shared_events : tuple of str
        Team-wide synchronised events.
    path : Path
        The system file.
    sources : tuple of Path
        Every file the system was read from (the system file first).
    layouts : dict of str to DataLayout
        Component or spec automaton name -> location x valuation of its states, for
        those declared with variables.
    observation : dict of str to dict of str to str
        Robot -> the other robots' team events it hears -> their link (``radio`` or
        ``direct``), for the robots the system's ``observation`` names (in instance
        order); a robot not in it hears what its local controllers need, over the radio.
    """

    name: str
    mode: str
    components: list[Automaton]
    specs: list[Spec]
    hybrid: dict[str, HybridAutomatonModel]
    policies: dict[str, str]
    parameters: dict[str, Scalar] = field(default_factory=dict)
    groups: dict[str, tuple[str, ...]] = field(default_factory=dict)
    event_map: dict[str, dict[str, str]] = field(default_factory=dict)
    models: dict[str, AutomatonModel] = field(default_factory=dict)
    shared_events: tuple[str, ...] = ()
    path: Path = Path()
    sources: tuple[Path, ...] = ()
    layouts: dict[str, DataLayout] = field(default_factory=dict)
    observation: dict[str, dict[str, str]] = field(default_factory=dict)

    @property
    def instances(self) -> list[str]:
        """Instance names in order."""
        return [c.name for c in self.components]

    def component(self, name: str) -> Automaton:
        """The component automaton of instance ``name``.

        Parameters
        ----------
        name : str
        """
        for c in self.components:
            if c.name == name:
                return c
        raise KeyError(f"system {self.name!r} has no instance {name!r}")


@dataclass
class _Instance:
    name: str
    index: int  # position of its declaration in 'instances'
    model: AutomatonModel | None = None


class _Builder:
    """State of one system expansion; every problem goes to a per-file collector."""

    def __init__(self, model: SystemModel, root: Path | None = None):
        self.model = model
        self.root = project_root(model.path) if root is None else Path(root)
        self.file: SystemFile = model.file
        self.pos: Positions = model.positions
        self.base = model.path.parent
        self.display = display_path
        self.out = Collector(display_path(model.path))
        self.files: dict[str, Collector] = {}
        self.cache: dict[str, Model | None] = {}
        self.instances: list[_Instance] = []
        self.failed: set[str] = set()  # groups whose instances could not be expanded
        self.reported: set[tuple[Any, ...]] = set()  # problems already reported once
        self.groups: dict[str, list[str]] = {}
        self.shared = list(dict.fromkeys(self.file.shared_events))
        self.team: dict[str, tuple[bool, bool]] = {}
        self.event_map: dict[str, dict[str, str]] = {}
        self.layouts: dict[str, DataLayout] = {}
        self.params: dict[str, Scalar] = {}

    # ----------------------------------------------------------------- helpers
    def diagnostics(self) -> list[Diagnostic]:
        found = list(self.out.diagnostics)
        for c in self.files.values():
            found += c.diagnostics
        return found

    def load(self, rel: str, where: tuple[Any, ...], kinds: Sequence[str]) -> Model | None:
        """Load a referenced file once; problems go to that file (or here if missing)."""
        key = self.display(self.base / rel)
        path = Path(key)
        if key not in self.cache:
            if not inside(path, self.root):
                self.out.add(
                    self.pos.value(where),
                    f"reference {excerpt(rel)} leaves the "
                    f"project folder {self.display(self.root)}; referenced files "
                    "must be inside it (a folder holding .git, pyproject.toml or "
                    ".hshc-project marks the top of a project)",
                )
                self.cache[key] = None
            elif not path.is_file():
                self.out.add(self.pos.value(where), f"file not found: {key}")
                self.cache[key] = None
            else:
                self.files[key] = Collector(key)
                self.cache[key] = parse_model(path, self.files[key])
        m = self.cache[key]
        if m is None or self.files.get(key, Collector(key)).diagnostics:
            return None
        if m.kind not in kinds:
            self.out.add(
                self.pos.value(where),
                f"{key} is a {m.kind!r} file, expected " + " or ".join(repr(k) for k in kinds),
            )
            return None
        return m

    # ----------------------------------------------------------------- parameters
    def parameters(self, overrides: Mapping[str, Any] | None) -> dict[str, Scalar]:
        params: dict[str, Scalar] = dict(self.file.parameters)
        for k, v in (overrides or {}).items():
            if k not in params:
                self.out.add(
                    self.pos.key(("parameters",)),
                    f"parameter override {k!r}: the "
                    f"system has no such parameter{did_you_mean(k, params)}",
                )
                continue
            value = _coerce(v)
            if value is None or isinstance(value, bool) != isinstance(params[k], bool):
                want = "true or false" if isinstance(params[k], bool) else "a number"
                self.out.add(
                    self.pos.key(("parameters", k)),
                    f"parameter override {k}={v!r}: expected {want}",
                )
                continue
            params[k] = value
        self.params = params
        return params

    def count(self, i: int, count: int | str) -> int | None:
        where = ("instances", i, "count")
        if isinstance(count, str):
            if count not in self.params:
                self.out.add(
                    self.pos.value(where),
                    f"count uses unknown parameter {count!r}{did_you_mean(count, self.params)}",
                )
                return None
            value: Any = self.params[count]
        else:
            value = count
        if isinstance(value, bool) or not float(value).is_integer() or value < 0:
            self.out.add(
                self.pos.value(where), f"count {count!r} = {value!r} is not a non-negative integer"
            )
            return None
        if value > MAX_COUNT:
            self.out.add(
                self.pos.value(where),
                f"count {count!r} = {value!r} is more than {MAX_COUNT} instances",
            )
            return None
        return int(value)

    # ----------------------------------------------------------------- instances
    def expand_instances(self) -> None:
        seen: dict[str, int] = {}
        for i, decl in enumerate(self.file.instances):
            where = ("instances", i, "name")
            if decl.count is None:
                if "{" in decl.name:
                    self.out.add(
                        self.pos.value(where),
                        f"instance name {decl.name!r} has a placeholder but no 'count'",
                    )
                    continue
                names = [decl.name]
                group = decl.group
            else:
                if "{i}" not in decl.name or "{instance}" in decl.name:
                    self.failed.add(decl.group or decl.name.replace("{i}", "").strip("_"))
                    self.out.add(
                        self.pos.value(where),
                        f"counted instance name {decl.name!r}"
                        " must contain '{i}' (replaced by 1..count)",
                    )
                    continue
                n = self.count(i, decl.count)
                if n is None:
                    self.failed.add(decl.group or decl.name.replace("{i}", "").strip("_"))
                    continue
                names = [decl.name.replace("{i}", str(k)) for k in range(1, n + 1)]
                group = decl.group or decl.name.replace("{i}", "").strip("_") or None
            for name in names:
                if not re.match(IDENT, name):
                    self.out.add(self.pos.value(where), f"instance name {name!r} is not a name")
                elif name in seen:
                    line = self.pos.value(("instances", seen[name]))[0]
                    self.out.add(
                        self.pos.value(where),
                        f"duplicate instance name {name!r} (also declared at line {line})",
                    )
                else:
                    seen[name] = i
                    self.instances.append(_Instance(name, i))
            if group is not None:
                self.groups.setdefault(group, []).extend(n for n in names if n in seen)
        for g in self.groups:
            if g in seen:
                self.out.add(
                    self.pos.value(("instances", seen[g], "name")),
                    f"instance name {g!r} is also the name of a group of instances",
                )

    def load_instances(self) -> None:
        for inst in self.instances:
            decl = self.file.instances[inst.index]
            m = self.load(
                decl.model, ("instances", inst.index, "model"), ("automaton", "hybrid_automaton")
            )
            if not isinstance(m, AutomatonModel):
                continue
            if decl.parameters and not isinstance(m, HybridAutomatonModel):
                self.out.add(
                    self.pos.key(("instances", inst.index, "parameters")),
                    f"{m.name!r} is not a hybrid automaton; it has no parameters",
                )
                continue
            if isinstance(m, HybridAutomatonModel):
                bad = [k for k in decl.parameters if k not in m.parameters]
                for k in bad:
                    self.out.add(
                        self.pos.key(("instances", inst.index, "parameters", k)),
                        f"model {m.name!r} has no parameter {k!r}{did_you_mean(k, m.parameters)}",
                    )
                if bad or not self.check_ranges(inst.index, m, decl.parameters):
                    continue
                if decl.parameters:
                    m = m.with_parameters(decl.parameters)
            inst.model = m

    def check_ranges(
        self, index: int, m: HybridAutomatonModel, overrides: Mapping[str, float]
    ) -> bool:
        """Overrides lie within the ``min``/``max`` the model declares for them."""
        from .checks import out_of_range

        ok = True
        for k, v in overrides.items():
            d = m.file.parameters[k]
            why = out_of_range(float(v), d.min, d.max)
            if why:
                self.out.add(
                    self.pos.value(("instances", index, "parameters", k)),
                    f"parameter {k!r} of {m.name!r} {why}",
                )
                ok = False
        return ok

    # ----------------------------------------------------------------- events
    def plant_automaton(self, inst: _Instance) -> Automaton:
        """The instance's automaton; a model with variables expanded with the system's
        parameters (its problems go to the model's file)."""
        m = inst.model
        assert m is not None
        if m.data is None:
            return m.to_automaton(inst.name)
        key = self.display(m.path)
        fout = self.files.setdefault(key, Collector(key))
        try:
            a, layout = expand_model(m.file, m.data, m.positions, fout, self.params, inst.name)
        except ModelError:
            return Automaton.from_lists(inst.name, ["error"], [], [], "error")
        self.layouts[inst.name] = layout
        return a

    def components(self) -> list[Automaton]:
        comps: list[Automaton] = []
        owner: dict[str, tuple[str, bool]] = {}
        for inst in self.instances:
            if inst.model is None:
                continue
            a = self.plant_automaton(inst)
            mapping = {e: e if e in self.shared else f"{inst.name}.{e}" for e in a.events}
            self.event_map[inst.name] = mapping
            for e, c, o in zip(a.events, a.controllable, a.observable, strict=True):
                g = mapping[e]
                if g in owner and owner[g][1] != bool(c) and ("shared", g) not in self.reported:
                    self.reported.add(("shared", g))
                    i = self.shared.index(g)
                    self.out.add(
                        self.pos.value(("shared_events", i)),
                        f"shared event {g!r} is "
                        f"{_ctrl(owner[g][1])} in {owner[g][0]!r} but {_ctrl(bool(c))} "
                        f"in {inst.name!r}",
                    )
                owner.setdefault(g, (inst.name, bool(c)))
                self.team.setdefault(g, (bool(c), bool(o)))
            comps.append(a.replace(events=tuple(mapping[e] for e in a.events)))
        if all(i.model is not None for i in self.instances):
            for i, s in enumerate(self.shared):
                if s not in owner:
                    self.out.add(
                        self.pos.value(("shared_events", i)),
                        f"shared event {s!r} is not an event of any instance",
                    )
        return comps

    # ----------------------------------------------------------------- specs
    def count_note(self, group: str) -> str:
        """`` (its count n_ugv = 0, line 28)`` for a counted group, else ``''``."""
        for i, decl in enumerate(self.file.instances):
            name = decl.group or decl.name.replace("{i}", "").strip("_")
            if decl.count is not None and name == group:
                c = decl.count
                value = f"{c} = {self.params.get(c)!r}" if isinstance(c, str) else repr(c)
                line = self.pos.value(("instances", i, "count"))[0]
                return f" (its count {value}, line {line})"
        return ""

    def target(self, value: str | list[str], role: str, where: tuple[Any, ...]) -> list[str]:
        """Instances a role is bound to (instance names, group names or 'all')."""
        names = [i.name for i in self.instances]
        if value == "all" or (isinstance(value, str) and value in self.failed):
            if role in self.failed or value in self.failed:
                return []  # the count is wrong; reported at the instance
            if role in self.groups:
                if not self.groups[role]:
                    self.out.add(
                        self.pos.value(where),
                        f"'all' binds role {role!r} to the instances of group {role!r}, "
                        f"which has none{self.count_note(role)}",
                    )
                return list(self.groups[role])
            if role in names:
                return [role]
            self.out.add(
                self.pos.value(where),
                f"'all' binds role {role!r} to the instances "
                f"of group {role!r}, but there is no such group"
                f"{did_you_mean(role, self.groups)}",
            )
            return []
        found: list[str] = []
        items = [value] if isinstance(value, str) else value
        for k, v in enumerate(items):
            at = where if isinstance(value, str) else (*where, k)
            if v in self.groups:
                if not self.groups[v]:
                    self.out.add(
                        self.pos.value(at),
                        f"role {role!r} is bound to group {v!r}, which has no instances"
                        f"{self.count_note(v)}",
                    )
                found += self.groups[v]
            elif v in names:
                found.append(v)
            else:
                self.out.add(
                    self.pos.value(at),
                    f"no instance or group {v!r}{did_you_mean(v, [*names, *self.groups])}",
                )
        if isinstance(value, list) and not value:
            self.out.add(self.pos.value(where), f"role {role!r} is bound to no instance")
        return list(dict.fromkeys(found))

    def bind_spec(
        self, k: int, b: SpecBinding, spec: SpecificationModel, policies: Mapping[str, str] | None
    ) -> list[Spec]:
        where = ("specifications", k)
        shared = set(self.shared)
        bare = [e.name for e in spec.file.events if "." not in e.name and e.name not in shared]
        default = (
            next(iter(b.bind))
            if len(b.bind) == 1
            else (b.for_each if not b.bind and b.for_each else None)
        )
        sfile = self.files[self.display(spec.path)]
        if bare and default is None:
            j = next(j for j, e in enumerate(spec.file.events) if e.name == bare[0])
            sfile.add(
                spec.positions.value(("events", j)),
                f"event {bare[0]!r} names no role "
                "and is not a shared event; write 'role.event' or bind exactly one role",
            )
            return []
        roles = set(spec.roles) | ({default} if bare and default else set())
        binding: dict[str, list[str]] = {}
        templated: dict[str, str] = {}
        for role, value in b.bind.items():
            if isinstance(value, str) and "{" in value and role in roles:
                if b.for_each is None:
                    self.out.add(
                        self.pos.value((*where, "bind", role)),
                        f"binding {value!r} of role {role!r} has a placeholder but the spec "
                        "has no 'for_each'",
                    )
                    return []
                templated[role] = value  # resolved per copy (replicate)
                continue
            if role not in roles:
                self.out.add(
                    self.pos.key((*where, "bind", role)),
                    f"role {role!r} is bound but "
                    f"spec {spec.name!r} has no {role}.* events"
                    f"{did_you_mean(role, roles)}",
                )
                continue
            binding[role] = self.target(value, role, (*where, "bind", role))
        for role in sorted(roles - set(b.bind) - {b.for_each}):
            self.out.add(
                self.pos.value(where),
                f"role {role!r} of spec {spec.name!r} is not "
                f"bound; add '{role}: <instance>' to 'bind'",
            )
        if b.for_each is None:
            if "{" in b.name:
                self.out.add(
                    self.pos.value((*where, "name")),
                    f"spec name {b.name!r} has a placeholder but no 'for_each'",
                )
                return []
            return [self.spec_automaton(b.name, spec, binding, policies)]
        return self.replicate(k, b, spec, roles, binding, policies, templated)

    def replicate(
        self,
        k: int,
        b: SpecBinding,
        spec: SpecificationModel,
        roles: set[str],
        binding: dict[str, list[str]],
        policies: Mapping[str, str] | None,
        templated: Mapping[str, str] | None = None,
    ) -> list[Spec]:
        where = ("specifications", k)
        role = b.for_each
        assert role is not None
        if role not in roles:
            self.out.add(
                self.pos.value((*where, "for_each")),
                f"for_each {role!r} is not a role of spec {spec.name!r}{did_you_mean(role, roles)}",
            )
            return []
        if "{i}" not in b.name and "{instance}" not in b.name:
            self.out.add(
                self.pos.value((*where, "name")),
                f"with for_each, spec name {b.name!r} must contain '{{i}}' or '{{instance}}'",
            )
            return []
        members = binding.get(role) or self.target(role, role, (*where, "for_each"))

        def fill(text: str, n: int, inst: str) -> str:
            return text.replace("{i}", str(n)).replace("{instance}", inst)

        out = []
        for n, inst in enumerate(members, 1):
            paired = {
                r: self.target(fill(t, n, inst), r, (*where, "bind", r))
                for r, t in (templated or {}).items()
            }
            out.append(
                self.spec_automaton(
                    fill(b.name, n, inst), spec, {**binding, **paired, role: [inst]}, policies
                )
            )
        return out

    def spec_automaton(
        self,
        name: str,
        spec: SpecificationModel,
        binding: Mapping[str, list[str]],
        policies: Mapping[str, str] | None,
    ) -> Spec:
        sfile = self.files[self.display(spec.path)]
        shared = set(self.shared)
        default = next(iter(binding)) if len(binding) == 1 else None
        expansion: dict[str, list[str]] = {}
        for j, e in enumerate(spec.file.events):
            role, dot, local = e.name.partition(".")
            if not dot:
                role, local = "", e.name
            if not role and local in shared:
                expansion[e.name] = [local]
                continue
            insts = binding.get(role or default or "", [])
            expansion[e.name] = self.team_events(j, e.name, local, insts, spec, sfile)
            self.check_declared(j, e, expansion[e.name], spec, sfile)
        self.check_policies(spec, policies, sfile)
        events = list(dict.fromkeys(g for gs in expansion.values() for g in gs))
        transitions = [
            (t.source, g, t.target)
            for t in spec.file.transitions
            for g in expansion.get(t.event, [])
        ]
        initial = next(s.name for s in spec.file.states if s.initial)
        roles = tuple((r, tuple(m)) for r, m in sorted(binding.items()) if len(m) > 1)
        if spec.data is not None:
            return replace(self.data_spec(name, spec, expansion, events, sfile), roles=roles)
        try:
            a = Automaton.from_lists(
                name,
                [s.name for s in spec.file.states],
                events,
                transitions,
                initial,
                marked=[s.name for s in spec.file.states if s.marked],
                controllable=[g for g in events if self.team.get(g, (False, True))[0]],
                observable=[g for g in events if self.team.get(g, (False, True))[1]],
            )
        except AutomatonError as err:
            sfile.add((1, 1), f"bound as {name!r}: {err}")
            a = Automaton.from_lists(name, [initial], [], [], initial)
        return Spec(name, a, spec.policies, spec.path, roles=roles)

    def data_spec(
        self,
        name: str,
        spec: SpecificationModel,
        expansion: Mapping[str, list[str]],
        events: list[str],
        sfile: Collector,
    ) -> Spec:
        """A bound spec with variables, expanded over its team events."""
        assert spec.data is not None
        attrs = (
            [g for g in events if self.team.get(g, (False, True))[0]],
            [g for g in events if self.team.get(g, (False, True))[1]],
        )
        try:
            a, layout = expand_model(
                spec.file, spec.data, spec.positions, sfile, self.params, name, expansion, attrs
            )
        except ModelError:
            a = Automaton.from_lists(name, ["error"], [], [], "error")
            return Spec(name, a, spec.policies, spec.path)
        self.layouts[name] = layout
        return Spec(name, a, spec.policies, spec.path, layout)

    def team_events(
        self,
        j: int,
        ref: str,
        local: str,
        insts: list[str],
        spec: SpecificationModel,
        sfile: Collector,
    ) -> list[str]:
        found: list[str] = []
        for inst in insts:
            mapping = self.event_map.get(inst)
            if mapping is None:
                continue  # its model failed to load; reported there
            if local in mapping:
                found.append(mapping[local])
                continue
            model = next(i.model for i in self.instances if i.name == inst)
            assert model is not None
            once = (str(spec.path), j, str(model.path))  # once per spec event and model
            if once not in self.reported:
                self.reported.add(once)
                sfile.add(
                    spec.positions.value(("events", j)),
                    f"event {ref!r}: instance "
                    f"{inst!r} (model {model.name!r}) has no event {local!r}"
                    f"{did_you_mean(local, mapping)}",
                )
        return list(dict.fromkeys(found))

    def check_declared(
        self, j: int, e: Any, team_events: list[str], spec: SpecificationModel, sfile: Collector
    ) -> None:
        for attr, k in (("controllable", 0), ("observable", 1)):
            declared = getattr(e, attr)
            if declared is None:
                continue
            for g in team_events:
                actual = self.team[g][k]
                once = (str(spec.path), j, attr)
                if actual != declared and once not in self.reported:
                    self.reported.add(once)
                    sfile.add(
                        spec.positions.value(("events", j, attr)),
                        f"event {e.name!r} is "
                        f"declared {attr}: {str(declared).lower()} but the plant event "
                        f"{g!r} is {'' if actual else 'not '}{attr}",
                    )
                    break

    def check_policies(
        self, spec: SpecificationModel, policies: Mapping[str, str] | None, sfile: Collector
    ) -> None:
        for n, pid in enumerate(spec.policies):
            at = spec.positions.value(("policies", n))
            if policies is None:
                sfile.add(
                    at, f"policy {pid!r} cannot be checked: the system has no 'policies' file"
                )
            elif pid not in policies:
                sfile.add(at, f"unknown policy id {pid!r}{did_you_mean(pid, policies)}")

    # ----------------------------------------------------------------- all
    def build(self, overrides: Mapping[str, Any] | None) -> System:
        params = self.parameters(overrides)
        self.expand_instances()
        self.load_instances()
        comps = self.components()
        policies: dict[str, str] | None = None
        if self.file.policies is not None:
            pm = self.load(self.file.policies, ("policies",), ("policies",))
            policies = pm.policies if isinstance(pm, PoliciesModel) else {}
        specs: list[Spec] = []
        for k, b in enumerate(self.file.specifications):
            sm = self.load(b.file, ("specifications", k, "file"), ("specification",))
            if isinstance(sm, SpecificationModel):
                specs += self.bind_spec(k, b, sm, policies)
        self.check_spec_names(specs)
        observation = self.observation()
        found = self.diagnostics()
        if found:
            raise ModelError(found)
        return System(
            name=self.file.name,
            mode=self.file.synthesis.mode,
            components=comps,
            specs=specs,
            hybrid={
                i.name: i.model for i in self.instances if isinstance(i.model, HybridAutomatonModel)
            },
            policies=dict(policies or {}),
            parameters=params,
            groups={g: tuple(v) for g, v in self.groups.items()},
            event_map=self.event_map,
            models={i.name: i.model for i in self.instances if i.model is not None},
            shared_events=tuple(self.shared),
            path=self.model.path,
            sources=(self.model.path, *(Path(k) for k in self.cache)),
            layouts=self.layouts,
            observation=observation,
        )

    # ----------------------------------------------------------------- observation
    def observation(self) -> dict[str, dict[str, str]]:
        """The ``observation`` entries resolved: robot -> heard team event -> link, with
        every robot, event and contradiction reported at its line."""
        names = [i.name for i in self.instances]
        owners: dict[str, list[str]] = {}
        for inst, m in self.event_map.items():
            for team in m.values():
                owners.setdefault(team, []).append(inst)
        out: dict[str, dict[str, str]] = {}
        where_of: dict[tuple[str, str], int] = {}
        for k, decl in enumerate(self.file.observation):
            robots = self.observers(k, decl.robot, names)
            events: list[tuple[int, str, bool]] = []
            for j, ref in enumerate(decl.hears):
                events += self.heard_events(k, j, ref, owners)
            for r in robots:
                for j, e, explicit in events:
                    at = ("observation", k, "hears", j)
                    if r in owners.get(e, ()):
                        if explicit:  # a group's event: each member hears the others'
                            self.out.add(
                                self.pos.value(at),
                                f"{e!r} is an event of {r!r} itself: a robot observes its "
                                "own events, list only what it hears from the others",
                            )
                        continue
                    had = out.setdefault(r, {}).get(e)
                    if had is not None and had != decl.link:
                        line = self.pos.value(("observation", where_of[(r, e)]))[0]
                        self.out.add(
                            self.pos.value(("observation", k, "link")),
                            f"{r!r} hears {e!r} over {decl.link!r} here and over {had!r} "
                            f"at line {line}: one link per event",
                        )
                        continue
                    out[r][e] = decl.link
                    where_of.setdefault((r, e), k)
        order = {n: i for i, n in enumerate(names)}
        return {r: out[r] for r in sorted(out, key=order.__getitem__)}

    def observers(self, k: int, robot: str, names: list[str]) -> list[str]:
        """The robots an ``observation`` entry is for: an instance, a group, or all."""
        if robot == "all":
            return list(names)
        if robot in self.groups:
            return list(self.groups[robot])
        if robot in names:
            return [robot]
        if robot not in self.failed:
            self.out.add(
                self.pos.value(("observation", k, "robot")),
                f"observation of unknown robot {robot!r} (an instance, a group or 'all')"
                + did_you_mean(robot, [*names, *self.groups]),
            )
        return []

    def heard_events(
        self, k: int, j: int, ref: str, owners: Mapping[str, list[str]]
    ) -> list[tuple[int, str, bool]]:
        """The team events an entry of ``hears`` names (``group.e``: every member's), each
        observable, with whether it was named as such (not through a group); problems at
        the entry's line."""
        at = self.pos.value(("observation", k, "hears", j))
        head, _, local = ref.partition(".")
        explicit = ref in owners
        if explicit:
            events = [ref]
        elif local and head in self.groups:
            events = [
                self.event_map[m][local]
                for m in self.groups[head]
                if local in self.event_map.get(m, {})
            ]
        else:
            events = []
        if not events:
            if head not in self.failed:
                self.out.add(at, f"unknown team event {ref!r}" + did_you_mean(ref, list(owners)))
            return []
        hidden = [e for e in events if not self.team.get(e, (False, True))[1]]
        if hidden:
            self.out.add(
                at,
                f"event {hidden[0]!r} is declared observable: false in its model: no "
                "robot can hear it",
            )
            return []
        return [(j, e, explicit) for e in events]

    def check_spec_names(self, specs: list[Spec]) -> None:
        seen: set[str] = set()
        for s in specs:
            if s.name in seen:
                k = next(
                    k
                    for k, b in enumerate(self.file.specifications)
                    if b.name == s.name or "{" in b.name
                )
                self.out.add(
                    self.pos.value(("specifications", k, "name")),
                    f"duplicate specification name {s.name!r}",
                )
            seen.add(s.name)


def _ctrl(c: bool) -> str:
    return "controllable" if c else "uncontrollable"


def _coerce(v: Any) -> Scalar | None:
    """A parameter value from the API or the command line (``'3'``, ``'true'``, 3)."""
    if isinstance(v, bool | int | float):
        return v
    if isinstance(v, str):
        t = v.strip().lower()
        if t in ("true", "false"):
            return t == "true"
        # ASCII digits only: Python's int() and float() also take '1_0', other scripts'
        # digits ('\u0661') and 'nan'/'inf', none of which is a number a user means here
        if _INT.fullmatch(t):
            return int(t)
        if _FLOAT.fullmatch(t):
            return float(t)
    return None


_INT = re.compile(r"[+-]?[0-9]+", re.ASCII)
_FLOAT = re.compile(r"[+-]?([0-9]+\.?[0-9]*|\.[0-9]+)(e[+-]?[0-9]+)?", re.ASCII)


#: Files or folders that mark the top folder of a project.
PROJECT_MARKERS = (".git", "pyproject.toml", ".hshc-project")


def project_root(system_file: str | Path) -> Path:
    """The project a system file belongs to: the nearest folder above it (or its own)
    holding ``.git``, ``pyproject.toml`` or ``.hshc-project``; without one, the current
    folder if the file is inside it, else the file's own folder.

    Parameters
    ----------
    system_file : str | Path

    Examples
    --------
    >>> root = Path(__file__).resolve().parents[2]
    >>> project_root(root / "models/factory/factory.yaml") == root
    True
    """
    folder = Path(os.path.abspath(system_file)).parent
    for d in (folder, *folder.parents):
        if any((d / m).exists() for m in PROJECT_MARKERS):
            return d
    here = Path.cwd()
    return here if inside(folder, here) else folder


def inside(path: str | Path, root: str | Path) -> bool:
    """Whether ``path``, symbolic links resolved, lies inside the folder ``root``.

    Parameters
    ----------
    path : str | Path
        The file.
    root : str | Path
    """
    p, r = os.path.realpath(path), os.path.realpath(root)
    return p == r or p.startswith(r.rstrip(os.sep) + os.sep)


def build_system(
    model: SystemModel, parameters: Mapping[str, Any] | None = None, root: Path | None = None
) -> System:
    """Expand a loaded system file; see :func:`load_system`.

    Parameters
    ----------
    model : SystemModel
    parameters : Mapping[str, Any] | None, optional
    root : Path | None, optional
    """
    return _Builder(model, root).build(parameters)


def load_system(
    path: str | Path, parameters: Mapping[str, Any] | None = None, root: str | Path | None = None
) -> System:
    """Load a team: its plant instances, bound specifications and policies.

    Parameters
    ----------
    path : str or Path
        A ``kind: system`` file.
    parameters : mapping, optional
        Overrides of the system's ``parameters`` (e.g. ``{"n_ugv": 3}``); values may be
        numbers, booleans or their text (``"3"``) as given on a command line.
    root : str or Path, optional
        The project folder every referenced file must be inside (symbolic links
        resolved); :func:`project_root` of ``path`` by default.

    Returns
    -------
    System

    Raises
    ------
    ModelError
        With every problem in the system file and in the files it references.

    Examples
    --------
    >>> from pathlib import Path
    >>> root = Path(__file__).resolve().parents[2]
    >>> S = load_system(root / "models/factory/factory.yaml", {"n_m2": 2})
    >>> [c.name for c in S.components]
    ['m1', 'm2_1', 'm2_2']
    >>> S.specs[0].automaton.events
    ('m1.finish', 'm2_1.start', 'm2_2.start')
    """
    out = Collector(display_path(path))
    model = parse_model(path, out)
    if model is not None and not isinstance(model, SystemModel):
        out.add((1, 1), f"a {model.kind!r} file is not a system; expected kind: system")
    out.raise_if_any()
    assert isinstance(model, SystemModel)
    return build_system(model, parameters, None if root is None else Path(root))
