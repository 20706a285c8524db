import pathlib
import sys

sys.path.insert(0, str(pathlib.Path(__file__).resolve().parents[1] / "python"))
from priortrack_fixtures import cli, cmu07, fixtures, run_cli  # noqa: E402,F401
