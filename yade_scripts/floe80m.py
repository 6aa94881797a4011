"""The 80 m floe (notch 26.7 m, ice 1.75 m, 12 s): `yade yade_scripts/floe80m.py [options]`.

Same options as floe.py; these defaults only set the size and the output folder.
"""
from icefloe.cli import main

main(size=80.0, out="out/floe80m")
