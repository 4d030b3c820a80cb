"""How GRBL 1.1 reads one line of G-code: cleaning, words, and the error codes it answers.

Place in the pipeline: used by the simulated GRBL controller (sim/grbl.py) to answer every line
the way the firmware does (gnea/grbl doc/csv/error_codes_en_US.csv for the codes). GRBL drops
spaces and comments ( (...) and ; to end of line ), folds letters to upper case, refuses a line
of 80 characters or more after cleaning (error 11), and reports the first problem it finds.
"""

from __future__ import annotations

from dataclasses import dataclass, field

LINE_BUFFER_SIZE = 80  # GRBL keeps at most 79 characters of a cleaned line

#: word letters GRBL 1.1 accepts (others: error 20, unsupported command)
VALUE_LETTERS = set("FIJKLNPRSTXYZ")

SUPPORTED_G = {0, 1, 2, 3, 4, 10, 17, 18, 19, 20, 21, 28, 30, 38.2, 38.3, 38.4, 38.5, 40, 43.1,
               49, 53, 54, 55, 56, 57, 58, 59, 61, 80, 90, 91, 91.1, 92, 92.1, 93, 94}
SUPPORTED_M = {0, 1, 2, 3, 4, 5, 7, 8, 9, 30, 56}
MOTION_G = {0, 1, 2, 3, 38.2, 38.3, 38.4, 38.5, 80}
NON_MODAL_G = {4, 10, 28, 30, 53, 92, 92.1}
AXIS_COMMANDS = {0, 1, 2, 3, 38.2, 38.3, 38.4, 38.5, 10, 28, 30, 92}  # each claims the axis words
G_GROUPS = [MOTION_G, {90, 91}, {20, 21}, {93, 94}, {17, 18, 19}, {54, 55, 56, 57, 58, 59},
            NON_MODAL_G, {91.1}, {40}, {43.1, 49}, {61}]
M_GROUPS = [{0, 1, 2, 30}, {3, 4, 5}, {7, 8, 9}, {56}]


class BlockError(Exception):
    """A line GRBL refuses: `code` is its error:N."""

    def __init__(self, code: int):
        super().__init__(code)
        self.code = code


def clean(raw: str) -> tuple[str, bool]:
    """GRBL's line cleaning: (cleaned line, overflowed)."""
    out: list[str] = []
    in_paren = False
    for ch in raw:
        if in_paren:
            if ch == ")":
                in_paren = False
            continue
        if ch == "(":
            in_paren = True
            continue
        if ch == ";":
            break
        if ch <= " ":
            continue
        out.append(ch.upper() if "a" <= ch <= "z" else ch)
    return "".join(out), len(out) >= LINE_BUFFER_SIZE


@dataclass
class Block:
    """One parsed G-code line: its G and M codes and value words."""

    g: list[float] = field(default_factory=list)
    m: list[float] = field(default_factory=list)
    words: dict[str, float] = field(default_factory=dict)

    def motion(self) -> float | None:
        for code in self.g:
            if code in MOTION_G:
                return code
        return None


def _number(text: str, i: int) -> tuple[float, int]:
    j = i
    if j < len(text) and text[j] in "+-":
        j += 1
    digits = 0
    dot = False
    while j < len(text) and (text[j].isdigit() or (text[j] == "." and not dot)):
        if text[j] == ".":
            dot = True
        else:
            digits += 1
        j += 1
    if digits == 0:
        raise BlockError(2)  # bad number format
    return float(text[i:j]), j


def parse(line: str) -> Block:
    """Parse a cleaned line into a Block, raising BlockError with GRBL's code."""
    block = Block()
    i = 0
    while i < len(line):
        letter = line[i]
        if not ("A" <= letter <= "Z"):
            raise BlockError(1)  # expected command letter
        value, i = _number(line, i + 1)
        if letter == "G":
            code = round(value, 1)
            if code == int(code):
                code = int(code)
            if code not in SUPPORTED_G:
                raise BlockError(20)
            block.g.append(code)
        elif letter == "M":
            if value != int(value):
                raise BlockError(23)  # M needs an integer value
            if int(value) not in SUPPORTED_M:
                raise BlockError(20)
            block.m.append(int(value))
        elif letter in VALUE_LETTERS:
            if letter in block.words:
                raise BlockError(25)  # repeated word
            if letter in "FSTPN" and value < 0:
                raise BlockError(4)  # negative value
            block.words[letter] = value
        else:
            raise BlockError(20)
    if sum(1 for c in block.g if c in AXIS_COMMANDS) > 1:
        raise BlockError(24)  # two commands that both use the axis words
    for groups, codes in ((G_GROUPS, block.g), (M_GROUPS, block.m)):
        for group in groups:
            if sum(1 for c in codes if c in group) > 1:
                raise BlockError(21)  # modal group violation
    return block
