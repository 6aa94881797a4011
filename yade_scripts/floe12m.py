"""The 12 m floe (notch 4 m, ice 1.75 m, 12 s): `yade yade_scripts/floe12m.py [options]`.

Same options as floe.py; these defaults only set the size and the output folder.
"""
from icefloe.cli import main

main(size=12.0, out="out/floe12m")
