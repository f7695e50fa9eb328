"""Pre-serialized CDR templates: moved to :mod:`geyer_sim.recording.cdr_template` (ROS-free,
shared by the walker node and the headless recorder); this name stays for existing imports."""

from ..recording.cdr_template import CdrTemplate, FieldGroup

__all__ = ["CdrTemplate", "FieldGroup"]
