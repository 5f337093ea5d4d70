"""Writes the LUT-format test vectors (README.txt here) and their MANIFEST.txt.

    python tests/vectors/lut_files/generate.py

Every file is written byte for byte from this script (CR LF, byte-order marks, malformed UTF-8
and control characters included), so the set can be reviewed here and regenerated. Both LUT
readers - controller/lut.py's read_lut and the FMU's lut.c - must give the verdict of the
manifest on every file (tests/controller/test_lut.py, tests/fmu/test_fmu_lut_files.py).
"""

from pathlib import Path
from typing import NamedTuple

import numpy as np

HERE = Path(__file__).resolve().parent
LIMIT = 4096                              # LUT_MAX_LINE (lut.h, controller/lut.py)
HEADER = "phase_rad,voltage_V"
CENTRES = ("-2.356194490192345", "-0.7853981633974483", "0.7853981633974483",
           "2.356194490192345")           # the bin centres of L = 4 (shortest round trip)
VOLTS = ("0.5", "3.25", "7", "12")
HALFWAY = "1.00000000000000011102230246251565404236316680908203125"   # 1 + 2^-53 exactly
BOM = "\ufeff"


def rows(volts=VOLTS, centres=CENTRES, eol="\n"):
    return "".join(f"{c},{v}{eol}" for c, v in zip(centres, volts))


def table(before="", header=HEADER, volts=VOLTS, eol="\n"):
    return before + header + eol + rows(volts, eol=eol)


def comment(size, eol="\n", fill="x"):
    """A comment line of exactly ``size`` bytes of UTF-8 without its line end."""
    text = "# "
    while len((text + fill).encode()) <= size:
        text += fill
    text += "x" * (size - len(text.encode()))
    assert len(text.encode()) == size
    return text + eol


def padded_row(size, centre=CENTRES[0], volt=VOLTS[0]):
    """A data line of exactly ``size`` bytes: the phase padded with leading zeros."""
    sign, digits = ("-", centre[1:]) if centre.startswith("-") else ("", centre)
    zeros = size - len(f"{sign}{digits},{volt}")
    return f"{sign}{'0' * zeros}{digits},{volt}"


def grid(L):
    """The bin centres of L bins as the readers compute them, shortest round trip."""
    return [repr(float(c)) for c in -np.pi + (np.arange(L) + 0.5) * (2 * np.pi / L)]


def utf8(text):
    return text.encode("utf-8")


# (file, bytes, verdict, the accepted voltages or the line the rejection names (0: the whole
# file), what it shows)
ACCEPT, REJECT = "accept", "reject"
L64 = grid(64)
V64 = [repr(0.25 * i) for i in range(64)]
CASES = [
    ("ok-plain.csv", utf8(table()), ACCEPT, VOLTS, "the header and four bins"),
    ("ok-comments-and-blanks.csv",
     utf8("# a comment\n\n \t \n\t  # an indented comment\n" + HEADER + "\n# between\n"
          + rows()[:-1].replace("\n", "\n\n# x\n") + "\n   \n# the end\n"),
     ACCEPT, VOLTS, "comments (also indented) and blank lines of spaces and tabs anywhere"),
    ("ok-crlf.csv", utf8(table("# CR LF\r\n", eol="\r\n")), ACCEPT, VOLTS, "CR LF line ends"),
    ("ok-mixed-line-ends.csv", utf8("# mixed\r\n" + HEADER + "\n" + rows(eol="\r\n")[:-2]
                                    .replace("\r\n", "\n", 1) + "\r\n"),
     ACCEPT, VOLTS, "LF and CR LF in one file"),
    ("ok-bom.csv", utf8(BOM + table()), ACCEPT, VOLTS, "a UTF-8 byte-order mark at the start"),
    ("ok-bom-crlf.csv", utf8(BOM + table("# BOM and CR LF\r\n", eol="\r\n")), ACCEPT, VOLTS,
     "a byte-order mark and CR LF"),
    ("ok-bom-comment.csv", utf8(BOM + "# comment first\n" + table()), ACCEPT, VOLTS,
     "a byte-order mark before a comment"),
    ("ok-no-final-newline.csv", utf8(table()[:-1]), ACCEPT, VOLTS, "the last line without LF"),
    ("ok-header-blanks.csv", utf8(table(header="\t phase_ rad ,\tvoltage _V \t")), ACCEPT, VOLTS,
     "spaces and tabs anywhere in the header"),
    ("ok-field-blanks.csv",
     utf8(HEADER + "\n" + "".join(f" \t{c} \t, \t{v}\t \n" for c, v in zip(CENTRES, VOLTS))),
     ACCEPT, VOLTS, "spaces and tabs around the fields"),
    ("ok-number-forms.csv",
     utf8(HEADER + "\n-2.356194490192345e0,5.\n-0.7853981633974483E+00,.25\n"
          "+0.7853981633974483,0007\n2.3561944901923450000,1.2e1\n"),
     ACCEPT, ("5", "0.25", "7", "12"), "exponents, a sign, a leading or trailing point, zeros"),
    ("ok-extreme-voltages.csv",
     utf8(table(volts=("-0", "4.9e-324", "1e-400", "1.7976931348623157e308"))),
     ACCEPT, ("-0.0", "5e-324", "0.0", "1.7976931348623157e+308"),
     "-0, the smallest subnormal, an underflow to 0, the largest double"),
    ("ok-long-digits.csv",
     utf8(table(volts=(HALFWAY, HALFWAY + "0" * 600 + "1", HALFWAY[:-1] + "4" + "9" * 600,
                       "7"))),
     ACCEPT, ("1.0", "1.0000000000000002", "1.0", "7"),
     "650-digit numbers at a rounding tie: ties to even, just above, just below"),
    ("ok-long-number-600.csv",
     utf8(HEADER + "\n" + padded_row(600) + "\n" + rows()[rows().index("\n") + 1:]),
     ACCEPT, VOLTS, "a 600-byte data line (leading zeros), once refused by the C reader"),
    ("ok-long-comment-600.csv", utf8(comment(600) + table()), ACCEPT, VOLTS,
     "a 600-byte comment, once refused by the C reader"),
    ("ok-limit-comment.csv", utf8(comment(LIMIT) + table()), ACCEPT, VOLTS,
     "a comment of exactly 4096 bytes"),
    ("ok-limit-data.csv",
     utf8(HEADER + "\n" + padded_row(LIMIT) + "\n" + rows()[rows().index("\n") + 1:]),
     ACCEPT, VOLTS, "a data line of exactly 4096 bytes"),
    ("ok-limit-crlf.csv", utf8(comment(LIMIT, "\r\n") + table(eol="\r\n")), ACCEPT, VOLTS,
     "4096 bytes and CR LF (the line end is not counted)"),
    ("ok-limit-utf8.csv", utf8(comment(LIMIT, fill="\u00e9") + table()), ACCEPT, VOLTS,
     "a comment of 4096 bytes of UTF-8 (2049 characters)"),
    ("ok-limit-bom.csv", utf8(BOM + comment(LIMIT) + table()), ACCEPT, VOLTS,
     "4096 bytes after a byte-order mark (the mark is not counted)"),
    ("ok-utf8-comments.csv",
     utf8("# f\u00fcr \u03c6 \u2208 [-\u03c0, \u03c0) \u2014 10 \u00b5m \u2713 \U0001f6f0\n"
          "# NEL\u0085, LS\u2028, PS\u2029, NBSP\u00a0 and a BOM\ufeff inside a comment\n"
          "#\ttabs\tin a comment\n" + table()),
     ACCEPT, VOLTS, "non-ASCII comments, also the characters str.splitlines() splits at"),
    ("ok-grid-tolerance.csv",
     utf8(HEADER + "\n-2.3561944896923450,0.5\n" + rows()[rows().index("\n") + 1:]),
     ACCEPT, VOLTS, "a bin centre 5e-10 rad off the grid (tolerance 1e-9)"),
    ("ok-64-bins.csv", utf8(HEADER + "\n" + rows(V64, L64)), ACCEPT, V64, "64 bins"),
    # -- rejected --
    ("bad-line-over-limit-comment.csv", utf8(comment(LIMIT + 1) + table()), REJECT, 1,
     "a comment of 4097 bytes"),
    ("bad-line-over-limit-data.csv",
     utf8(HEADER + "\n" + padded_row(LIMIT + 1) + "\n" + rows()[rows().index("\n") + 1:]),
     REJECT, 2, "a data line of 4097 bytes"),
    ("bad-line-over-limit-utf8.csv", utf8(table() + comment(LIMIT + 1, fill="\u00e9")), REJECT,
     6, "4097 bytes of UTF-8 in 2050 characters: the limit counts bytes"),
    ("bad-line-over-limit-crlf.csv", utf8(table("# x\r\n" + comment(LIMIT + 1, "\r\n"),
                                                eol="\r\n")),
     REJECT, 2, "4097 bytes before CR LF"),
    ("bad-cr-line-ends.csv", utf8(table(eol="\r")), REJECT, 1,
     "CR alone as the line end (a control character)"),
    ("bad-cr-inside.csv", utf8(table("# one\rtwo\n")), REJECT, 1, "a CR inside a line"),
    ("bad-cr-at-end.csv", utf8(table()[:-1] + "\r"), REJECT, 5, "a CR without LF ending the file"),
    ("bad-form-feed.csv", utf8(table("# page\fbreak\n")), REJECT, 1,
     "a form feed in a comment (str.splitlines() split there)"),
    ("bad-vertical-tab.csv", utf8(HEADER + "\n\v" + rows()), REJECT, 2,
     "a vertical tab before a number (float() and isspace() skip it)"),
    ("bad-group-separator.csv", utf8(table("# a\x1db\n")), REJECT, 1,
     "U+001D in a comment (str.splitlines() split there)"),
    ("bad-nul.csv", utf8(table().replace("0.5\n", "0.5\x00junk\n")), REJECT, 2,
     "a NUL after a number (a C string would end there)"),
    ("bad-escape.csv", utf8(table("# \x1b[1mbold\n")), REJECT, 1, "an escape character"),
    ("bad-delete.csv", utf8(table("# rub\x7fout\n")), REJECT, 1, "a DEL character"),
    ("bad-latin1.csv", table("# caf\u00e9\n").encode("latin-1"), REJECT, 1,
     "Latin-1 in a comment: not UTF-8"),
    ("bad-utf8-overlong.csv", b"# \xc0\xaf\n" + utf8(table()), REJECT, 1,
     "an overlong UTF-8 form"),
    ("bad-utf8-surrogate.csv", utf8(table()) + b"# \xed\xa0\x80\n", REJECT, 6,
     "an encoded surrogate"),
    ("bad-utf8-truncated.csv", utf8(table("# x\n")) + b"# \xe2\x82\n", REJECT, 7,
     "a UTF-8 sequence cut by the line end"),
    ("bad-utf8-beyond-unicode.csv", b"# \xf4\x90\x80\x80\n" + utf8(table()), REJECT, 1,
     "a code point above U+10FFFF"),
    ("bad-utf16.csv", table().encode("utf-16"), REJECT, 1, "UTF-16 with its byte-order mark"),
    ("bad-bom-twice.csv", utf8(BOM + BOM + table()), REJECT, 1,
     "two byte-order marks: the second is part of the header line"),
    ("bad-bom-in-data.csv", utf8(table().replace("-0.78", BOM + "-0.78")), REJECT, 3,
     "a byte-order mark before a number"),
    ("bad-trailing-comment.csv", utf8(table().replace("12\n", "12 # the largest\n")), REJECT, 5,
     "a comment after the data on its line"),
    ("bad-quoted-fields.csv", utf8(table().replace("-0.7853981633974483,3.25",
                                                   '"-0.7853981633974483","3.25"')),
     REJECT, 3, "quoted fields (Python's csv module took them)"),
    ("bad-quoted-header.csv", utf8(table(header='"phase_rad","voltage_V"')), REJECT, 1,
     "a quoted header"),
    ("bad-underscore.csv", utf8(table(volts=("0.5", "3.25", "7", "1_2"))), REJECT, 5,
     "a digit separator (Python's float() took it)"),
    ("bad-arabic-digits.csv", utf8(table(volts=("0.5", "3.25", "\u0667", "12"))), REJECT, 4,
     "an Arabic-Indic digit (Python's float() took it)"),
    ("bad-nbsp-around-number.csv", utf8(table(volts=("0.5", "\u00a03.25", "7", "12"))), REJECT,
     3, "a no-break space before a number (Python's float() skips it)"),
    ("bad-nbsp-before-comment.csv", utf8("\u00a0# not a comment\n" + table()), REJECT, 1,
     "a no-break space before '#': not a comment, so not the header either"),
    ("bad-em-space-line.csv", utf8(table().replace("\n-0.78", "\n\u2003\n-0.78")), REJECT, 3,
     "a line holding an em space only: not blank"),
    ("bad-hex.csv", utf8(table(volts=("0.5", "0x1p1", "7", "12"))), REJECT, 3,
     "a hexadecimal number (strtod() takes it)"),
    ("bad-inf.csv", utf8(table(volts=("0.5", "3.25", "inf", "12"))), REJECT, 4, "inf"),
    ("bad-nan.csv", utf8(table(volts=("nan", "3.25", "7", "12"))), REJECT, 2, "nan"),
    ("bad-infinity.csv", utf8(table(volts=("0.5", "3.25", "7", "-Infinity"))), REJECT, 5,
     "-Infinity"),
    ("bad-overflow.csv", utf8(table(volts=("0.5", "3.25", "1e999", "12"))), REJECT, 4,
     "1e999, beyond the largest double"),
    ("bad-semicolon.csv", utf8(table().replace(",0.5", ";0.5")), REJECT, 2, "a semicolon"),
    ("bad-tab-separated.csv", utf8(table().replace(",3.25", "\t3.25")), REJECT, 3,
     "a tab as the separator"),
    ("bad-three-fields.csv", utf8(table().replace(",7\n", ",7,8\n")), REJECT, 4, "three fields"),
    ("bad-trailing-comma.csv", utf8(table().replace(",7\n", ",7,\n")), REJECT, 4,
     "a trailing comma"),
    ("bad-empty-field.csv", utf8(table().replace(",12\n", ",\n")), REJECT, 5, "an empty field"),
    ("bad-decimal-comma.csv", utf8(table().replace(",3.25", ",3,25")), REJECT, 3,
     "a decimal comma"),
    ("bad-space-in-number.csv", utf8(table().replace(",3.25", ",3. 25")), REJECT, 3,
     "a space inside a number"),
    ("bad-lone-point.csv", utf8(table(volts=("0.5", ".", "7", "12"))), REJECT, 3,
     "a point without digits"),
    ("bad-exponent-without-digits.csv", utf8(table(volts=("0.5", "3.25", "7e", "12"))), REJECT,
     4, "an exponent without digits"),
    ("bad-exponent-only.csv", utf8(table(volts=("e5", "3.25", "7", "12"))), REJECT, 2,
     "an exponent without a mantissa"),
    ("bad-two-signs.csv", utf8(table(volts=("0.5", "3.25", "+-7", "12"))), REJECT, 4,
     "two signs"),
    ("bad-negative-voltage.csv", utf8(table(volts=("0.5", "-3.25", "7", "12"))), REJECT, 3,
     "a negative voltage"),
    ("bad-off-grid.csv", utf8(table().replace("\n0.785398163397", "\n0.785398165397")),
     REJECT, 4, "a bin centre 2e-9 rad off the grid"),
    ("bad-missing-bin.csv", utf8(HEADER + "\n" + rows()[:rows().rindex("\n", 0, -1) + 1]),
     REJECT, 2, "three bins on the grid of four: off the grid of three"),
    ("bad-one-bin.csv", utf8(HEADER + "\n0,1\n"), REJECT, 0, "one bin"),
    ("bad-header-only.csv", utf8(HEADER + "\n"), REJECT, 0, "the header and no data"),
    ("bad-empty.csv", b"", REJECT, 0, "an empty file"),
    ("bad-only-comments.csv", utf8("# a\n\n# b\n"), REJECT, 0, "comments and blank lines only"),
    ("bad-no-header.csv", utf8(rows()), REJECT, 1, "data without the header"),
    ("bad-wrong-header.csv", utf8(table(header="phase,voltage")), REJECT, 1, "another header"),
    ("bad-columns-swapped.csv", utf8(table(header="voltage_V,phase_rad")), REJECT, 1,
     "the columns swapped"),
    ("bad-header-twice.csv", utf8(table().replace(HEADER + "\n", HEADER + "\n" + HEADER + "\n")),
     REJECT, 2, "the header twice"),
]


def manifest():
    lines = ["# The LUT-format test vectors: <file> accept <voltages> <what> | <file> reject "
             "<line> <what>",
             "# <voltages>: the table read (Python repr, comma-separated); <line>: the line the "
             "rejection names (0: the whole file)",
             "# written by generate.py, which says how each file is made"]
    for name, _, verdict, expected, what in CASES:
        value = ",".join(expected) if verdict == ACCEPT else str(expected)
        lines.append(f"{name} {verdict} {value} {what}")
    return "\n".join(lines) + "\n"


def write_largest(path, size):
    """The one vector too large to store: a valid LUT file of exactly ``size`` bytes
    (LUT_MAX_FILE_SIZE), comments of the longest lines and then four bins; its voltages."""
    data = utf8(table(volts=("1", "2", "3", "4")))
    line = b"#" * LIMIT + b"\n"
    count, rest = divmod(size - len(data), len(line))
    with open(path, "wb") as f:
        f.write(line * count + b"#" * (rest - 1) + b"\n" + data)
    return (1.0, 2.0, 3.0, 4.0)


class Case(NamedTuple):
    path: Path
    verdict: str          # "accept" or "reject"
    expected: object      # accept: the voltages (tuple of float); reject: the line (int, 0: file)
    what: str


def read_manifest(path=HERE / "MANIFEST.txt"):
    """The cases of MANIFEST.txt, in its order."""
    cases = []
    for line in path.read_text().splitlines():
        if line.startswith("#"):
            continue
        name, verdict, value, what = line.split(" ", 3)
        expected = (tuple(float(v) for v in value.split(",")) if verdict == ACCEPT
                    else int(value))
        cases.append(Case(path.parent / name, verdict, expected, what))
    return cases


def main():
    names = [case[0] for case in CASES]
    assert len(set(names)) == len(names), "duplicate file names"
    for old in HERE.glob("*.csv"):
        if old.name not in names:
            old.unlink()
    for name, data, *_ in CASES:
        (HERE / name).write_bytes(data)
    (HERE / "MANIFEST.txt").write_text(manifest())
    print(f"wrote {len(CASES)} LUT files and MANIFEST.txt to {HERE}")


if __name__ == "__main__":
    main()
