"""What GRBL 1.1's error:N and ALARM:N codes mean, for the messages of the GRBL streamer.

Place in the pipeline: the `send` stage turns a device answer into a one-line explanation.
Meanings follow gnea/grbl doc/csv/error_codes_en_US.csv and alarm_codes_en_US.csv.
"""

from __future__ import annotations

ERRORS: dict[int, str] = {
    1: "expected command letter (a G-code word had no letter)",
    2: "bad number format (a word's value is missing or malformed)",
    3: "invalid statement (a '$' command GRBL does not know)",
    4: "negative value where a positive one is expected",
    5: "homing is not enabled in the settings ($22)",
    6: "step pulse time must be at least 3 microseconds",
    7: "EEPROM read failed; defaults restored",
    8: "'$' command only valid when the machine is idle",
    9: "G-code locked out during an alarm or jog",
    10: "soft limits need homing enabled ($22=1)",
    11: "line too long (more than 79 characters after cleaning)",
    12: "setting would exceed the maximum step rate",
    13: "safety door opened",
    14: "startup or build-info line too long for the EEPROM",
    15: "jog target exceeds machine travel",
    16: "invalid jog command",
    17: "laser mode needs PWM output",
    20: "unsupported or invalid G-code command",
    21: "more than one command of one modal group in the line",
    22: "feed rate not set",
    23: "a command needs an integer value",
    24: "two commands in one line both need the axis words",
    25: "repeated G-code word in the line",
    26: "no axis words for a command that needs them",
    27: "invalid line number",
    28: "a command is missing a required value word",
    29: "G59.x work coordinate systems are not supported",
    30: "G53 only allowed with G0 and G1",
    31: "axis words found where no command uses them",
    32: "G2/G3 arcs need at least one in-plane axis word",
    33: "invalid motion target",
    34: "invalid arc radius",
    35: "G2/G3 arcs need at least one in-plane offset word",
    36: "unused value words in the line",
    37: "G43.1 tool length offset not on the tool length axis",
    38: "tool number greater than supported",
}

ALARMS: dict[int, str] = {
    1: "hard limit triggered: position is likely lost, home again ($H)",
    2: "soft limit: a move goes past the machine travel ($130/$131); position kept, unlock with $X",
    3: "reset while moving: position may be lost, home again ($H)",
    4: "probe fail: probe not in the expected initial state",
    5: "probe fail: no contact within the programmed travel",
    6: "homing fail: the homing cycle was reset",
    7: "homing fail: safety door opened during homing",
    8: "homing fail: pull-off did not clear the limit switch",
    9: "homing fail: limit switch not found within the search distance",
}


def error_meaning(code: int) -> str:
    return ERRORS.get(code, "unknown error code")


def alarm_meaning(code: int) -> str:
    return ALARMS.get(code, "unknown alarm code")
