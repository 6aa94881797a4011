"""A notched floating sea-ice floe cracked by a flat jack: the generic YADE script.

    yade -n -x yade_scripts/floe.py --size 30 --out out/floe30m [--seed 2 ...]
    yade-batch table.txt yade_scripts/floe.py      (columns named like FloeSpec fields)

Writes breaks.csv, history.csv, run.json, figures/ and the acoustic record in --out.
"""
from icefloe.cli import main

main()
