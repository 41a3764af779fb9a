"""The robots: bodies' controllers and kinds (fleet), planning, mission signals."""
