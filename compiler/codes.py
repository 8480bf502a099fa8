"""Every diagnostic code with its title, in one place.

Errors (E) stop compilation; warnings (W) come from `bnet lint` and can be silenced in the
file with a comment `# bnet: allow W101` on the line itself or the line above, or for the
whole file with `# bnet: allow-file W101`.  docs/language.md lists them with examples.
"""

from __future__ import annotations

from dataclasses import dataclass
from enum import StrEnum


class Severity(StrEnum):
    ERROR = "error"
    WARNING = "warning"


@dataclass(frozen=True)
class Code:
    code: str
    title: str

    @property
    def severity(self) -> Severity:
        return Severity.ERROR if self.code.startswith("E") else Severity.WARNING


SYNTAX = Code("E001", "syntax error")
UNREADABLE_FILE = Code("E002", "file cannot be read")

MODULE_NOT_FOUND = Code("E101", "module not found")
IMPORT_CYCLE = Code("E102", "import cycle")
NOT_EXPORTED = Code("E103", "name not declared in module")
NAME_CLASH = Code("E104", "name clash")

UNDEFINED_NAME = Code("E201", "undefined name")
DUPLICATE_NAME = Code("E202", "duplicate declaration")
WRONG_KIND = Code("E203", "wrong kind of name")

TYPE_MISMATCH = Code("E301", "type mismatch")
MISSING_UNIT = Code("E302", "number without a unit")
UNKNOWN_TYPE = Code("E303", "unknown type")
BAD_ARGUMENTS = Code("E304", "wrong arguments")
NOT_CONSTANT = Code("E305", "value must be a constant")
NOT_FINITE = Code("E306", "number too large or not a number")
TOO_DEEP = Code("E307", "expression nested too deeply")

PATTERN_WIDTH = Code("E401", "pattern width differs from the behavior count")
PATTERN_CHARACTER = Code("E402", "invalid pattern character")
PATTERN_OVERLAP = Code("E403", "overlapping patterns")
UNCOVERED_CONDITIONS = Code("E404", "applicability vectors without weights")
WEIGHT_COUNT = Code("E405", "weight count differs from the behavior count")
BAD_WEIGHT = Code("E406", "negative or non-finite weight")
TOO_MANY_BEHAVIORS = Code("E407", "too many behaviors in one fusion primitive")
FUSION_SHAPE = Code("E408", "fusion primitive section missing or repeated")

NETWORK_CYCLE = Code("E501", "cycle in a behavior network")
BAD_ARROW = Code("E502", "unknown arrow")
UNREACHABLE_NODE = Code("E503", "node not linked to the network")
RECURSIVE_NETWORK = Code("E504", "network contains itself")
EMPTY_NETWORK = Code("E505", "network without steps")

UNKNOWN_PRIORITY = Code("E601", "unknown priority")
IDLE_TASK = Code("E602", "not exactly one idle task")
TASK_SHAPE = Code("E603", "task missing priority or repeated setting")

POSTURE_BOUND_TWICE = Code("E701", "posture bound twice for one user")
ATTENTION_BOUND = Code("E702", "attention posture bound to a task")
BAD_CLOTHING = Code("E703", "clothing parts wrong or missing")
BAD_COLOR = Code("E704", "unknown color")

UNKNOWN_SETTING = Code("E801", "unknown or repeated setting")
BAD_QUEUE_POLICY = Code("E802", "unknown queue policy")

UNKNOWN_ELEMENT = Code("E901", "unknown world element")
BAD_ELEMENT = Code("E902", "world element properties wrong or missing")
OUTSIDE_BOUNDS = Code("E903", "world element outside the bounds")
WORLD_SHAPE = Code("E904", "world without bounds or robot, or with two")
TARGET_NOT_PLACED = Code("E905", "declared target not placed in a world")

SCENARIO_SHAPE = Code("E951", "scenario setting missing or repeated")
BAD_ACTION = Code("E952", "unknown action or wrong action arguments")
BAD_TRIGGER = Code("E953", "unknown scenario event")
EXPECTATION_MISMATCH = Code("E954", "expected row contradicts the program")

NOT_A_USER = Code("E961", "population habit of someone who cannot have it")
NOT_POSITIVE = Code("E962", "population rate or time not above zero")
JUDGED_NOT_EXPECTED = Code("E963", "population together with expected rows")
BAD_HABIT = Code("E964", "unknown population habit or wrong arguments")

UNUSED = Code("W101", "unused declaration")
WEIGHT_ON_INAPPLICABLE = Code("W102", "weight on a behavior the row marks inapplicable")
ZERO_ROW = Code("W103", "all-zero weight row")
UNREACHABLE_ROW = Code("W104", "row no applicability vector can reach")
SHADOWED = Code("W105", "shadowed name")
UNREQUESTED_TASK = Code("W106", "task no posture requests")
NEVER_ACHIEVED = Code("W107", "goal that can never be achieved")
MISSING_LINK = Code("W108", "steps on one line without a link")

ALL_CODES: dict[str, Code] = {
    value.code: value for value in list(globals().values()) if isinstance(value, Code)
}
