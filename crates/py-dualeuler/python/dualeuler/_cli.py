"""The ``dualeuler`` console script: the wheel's copy of the Rust command line."""

import signal
import sys

from dualeuler import _core


def main() -> None:
    """Run ``dualeuler`` on ``sys.argv`` and exit with its status."""
    # The command runs with the GIL released, so Python would raise KeyboardInterrupt only
    # after it returns; the default action ends the program at once, as it ends the binary.
    signal.signal(signal.SIGINT, signal.SIG_DFL)
    sys.exit(_core.main(sys.argv))
