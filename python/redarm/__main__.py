"""``python -m redarm --version``: the package's version (the Rust crate's)."""

import sys

from . import __version__


def main(argv: "list[str]") -> int:
    if argv in ([], ["--version"], ["-V"]):
        print(f"redarm {__version__}")
        return 0
    print("usage: python -m redarm --version", file=sys.stderr)
    return 2


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
