# The documentation site: .venv/bin/mkdocs build --strict (run by .ci/run after the
# tests; pip install -e '.[docs]').  Guides are docs/*.md, the language reference is
# generated (hshc schema --reference docs/reference), the API pages come from the
# docstrings (mkdocstrings, numpy style), the tutorial from docs/tutorial/tutorial.py.
site_name: hshc
site_description: Supervisory control of heterogeneous robot teams
docs_dir: docs
site_dir: site
theme:
  name: mkdocs
  navigation_depth: 3
exclude_docs: |
  diagrams/*.py
  griffe_roles.py
  tutorial/*.ipynb
  tutorial/*.py
validation:
  omitted_files: warn
  absolute_links: warn
  unrecognized_links: warn
  anchors: warn
markdown_extensions:
  - toc:
      permalink: true
  - tables
  - admonition
  - pymdownx.superfences
plugins:
  - search
  - mkdocstrings:
      default_handler: python
      handlers:
        python:
          paths: [.]
          options:
            extensions:
              - docs/griffe_roles.py:SphinxRoles
            docstring_style: numpy
            show_source: false
            show_root_heading: true
            show_root_full_path: false
            members_order: source
            show_if_no_docstring: false
            filters: ["!^_"]
            heading_level: 2
            merge_init_into_class: true
            show_signature_annotations: false
nav:
  - Home: index.md
  - Tutorial: tutorial.md
  - Guides:
      - The model language: model-language.md
      - The paper's models: paper-models.md
      - Architecture: architecture.md
      - Engine: engine.md
      - Simulation: simulation.md
      - Control: control.md
      - Runtime: runtime.md
      - Review: review.md
      - Deploy: deploy.md
      - Performance: performance.md
  - Language reference:
      - reference/index.md
      - System: reference/system.md
      - Automaton: reference/automaton.md
      - Hybrid automaton: reference/hybrid_automaton.md
      - Specification: reference/specification.md
      - Policies: reference/policies.md
      - Scenario: reference/scenario.md
      - Campaign: reference/campaign.md
      - Sources: reference/sources.md
      - Controllers: reference/controllers.md
  - Python API:
      - api/index.md
      - Models: api/model.md
      - Automata: api/des.md
      - Synthesis: api/synthesis.md
      - Simulation: api/sim.md
      - Review: api/review.md
