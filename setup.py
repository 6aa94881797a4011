"""icefrac: sea-ice fracture in YADE and the sound it makes under water."""
from setuptools import setup

setup(
    name="icefrac",
    version="0.1.0",
    description=("Random-particle sea-ice floe fracture (YADE plug-in icefloe), "
                 "the hydrophone record of its crack jumps (icefrac_acoustics) and "
                 "studies of many runs on Dask (icefrac_study)"),
    packages=["icefrac_acoustics", "icefrac_study", "icefloe"],
    package_dir={"icefrac_acoustics": "icefrac_acoustics",
                 "icefrac_study": "icefrac_study",
                 "icefloe": "yade_scripts/icefloe"},
    python_requires=">=3.10",
    install_requires=["numpy", "scipy", "pyfftw", "numba", "llvmlite", "matplotlib", "obspy"],
    extras_require={"test": ["pytest"]},
    entry_points={"console_scripts": ["icefrac-acoustics=icefrac_acoustics.cli:main",
                                      "icefrac-study=icefrac_study.cli:main"]},
)
