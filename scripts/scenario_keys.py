"""Write docs/scenario-keys.md: every scenario key with its type, default,
unit and meaning, generated from the definitions
(:func:`compare.workbench.scenario_keys_markdown`).  Run it after changing a
field of continuum.ModelParams, continuum.BiaxialSettings or
dem.BiaxialConfig (or its docstring entry), a tolerance or a [compare]
option; tests/test_scenario_keys.py fails while the page is stale.

    python scripts/scenario_keys.py [--out FILE]

``--out FILE`` writes the page there instead (a second of work; tests/test_scripts.py).
"""

import argparse
from pathlib import Path

from compare.workbench import scenario_keys_markdown

OUT = Path(__file__).resolve().parents[1] / "docs" / "scenario-keys.md"

if __name__ == "__main__":
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--out", type=Path, default=OUT, help="the page (default docs/scenario-keys.md)")
    out = ap.parse_args().out
    if not out.parent.is_dir():
        ap.exit(2, f"scenario_keys.py: --out {out}: directory {out.parent} does not exist\n")
    out.write_text(scenario_keys_markdown(), encoding="utf-8")
    print(f"wrote {out}")
