"""Command line and ``yade-batch`` parameters of a floe run.

Every :class:`~icefloe.spec.FloeSpec` field is an option ``--field-name`` and a
column ``field_name`` of a ``yade-batch`` table (through YADE's
``readParamsFromTable``).  Precedence: command line, then table, then the
script's defaults, then FloeSpec's.
"""
import argparse
import ast
import sys
import time

from .spec import FloeSpec, spec_field_names


def _value(text):
    """A number if ``text`` reads as one, else the text (the spec checks the type)."""
    try:
        return ast.literal_eval(text)
    except (ValueError, SyntaxError):
        return text


# What each option is, in its unit (FloeSpec's docstring says more).
OPTION_HELP = {
    "size": "floe side L, m", "notch": "notch length a0, m (default L/3)",
    "thickness": "ice thickness H, m", "lmin": "minimum particle distance, m",
    "lmax": "link range, m (default 2 lmin)",
    "particles": "particle count (default: the paper's density)",
    "lattice": "particle generator: rsa or paper",
    "young": "link micro-modulus E, Pa", "strength": "link micro-strength ft, Pa",
    "ductility": "link ductility eps_b/eps_p", "softening": "strain or crack-band",
    "ductility_spacing": "spacing at which --ductility holds (crack-band), m",
    "compression": "compressive over tensile strength fc/ft",
    "strength_cov": "coefficient of variation of the link strengths",
    "density": "ice density, kg/m3", "damping": "YADE's local damping coefficient (0-1)",
    "viscous_time": "tau = eta/E of the viscous link stress, s (0: none)",
    "dt_safety": "fraction of the stable time step used",
    "duration": "simulated time (the record's length), s",
    "cod_rate": "COD ramp rate, m/s",
    "jack_length": "flat jack's length along the notch, m (default 0.4 a0)",
    "gauge_particles": "particles per notch face the COD gauge averages",
    "servo_every": "steps between servo updates",
    "servo_filter": "COD filter's time constant, s",
    "servo_kp": "servo's proportional gain (COD error to stroke)",
    "servo_ki": "servo's integral gain, 1/s", "seed": "random seed of the packing",
    "ice": "the ice the sound crosses: elastic or fluid",
    "vtk": "interval between ParaView frames, s of simulated time (0: none)",
    "progress_every": "wall-time interval between progress lines, s",
}


# Options whose default follows the others (their help says how).
_DERIVED = ("notch", "lmax", "particles", "jack_length")


def parser(defaults=None):
    """The options, each help with its unit and the default this run would
    take (``defaults``: the script's and the table's, over FloeSpec's)."""
    p = argparse.ArgumentParser(
        prog="floe.py", description="Notched sea-ice floe cracked by a flat jack (YADE).",
        epilog="Any FloeSpec field is an option (icefloe/spec.py: FloeSpec's docstring).")
    given = {k: v for k, v in (defaults or {}).items() if v is not None}
    try:
        shown = FloeSpec(**given)
    except (TypeError, ValueError):  # refused with its reason once the options are read
        shown = FloeSpec()
    for name in spec_field_names():
        flag = "--" + name.replace("_", "-")
        if name == "hydrophone":
            p.add_argument(flag, nargs=3, type=_value, metavar=("X", "Y", "Z"),
                           help="hydrophone position, m (default: L+1.75, L/2, 5)")
        elif name == "out":
            p.add_argument(flag, dest=name, default=None, help="output folder")
        elif name == "acoustics":
            p.add_argument("--no-acoustics", dest="acoustics", action="store_false",
                           default=None, help="skip the hydrophone record")
        elif name == "figures":
            p.add_argument("--no-figures", dest="figures", action="store_false", default=None,
                           help="draw no figures (figures/ is not written)")
        elif name == "energy":
            p.add_argument("--no-energy", dest="energy", action="store_false", default=None,
                           help="YADE's energy tracker off: a cheaper step, no energy balance")
        else:
            default = "" if name in _DERIVED else f" (default {getattr(shown, name)!r})"
            p.add_argument(flag, dest=name, type=_value, default=None,
                           help=OPTION_HELP[name] + default)
    return p


def table_params(defaults):
    """``defaults`` overridden by a ``yade-batch`` table row, when YADE gives one."""
    try:
        from yade import utils
        import yade.params
    except ImportError:
        return dict(defaults)
    names = spec_field_names()
    utils.readParamsFromTable(noTableOk=True, **{n: defaults.get(n) for n in names})
    return {n: getattr(yade.params.table, n) for n in names}


def spec_from_args(argv, defaults):
    """A checked FloeSpec from command-line ``argv`` over ``defaults`` (dict)."""
    values = table_params(defaults)
    args = vars(parser(values).parse_args(argv))
    values.update({k: v for k, v in args.items() if v is not None})
    # unset derived values (notch, particles, jack, hydrophone) follow the size
    values = {k: v for k, v in values.items() if v is not None}
    return FloeSpec(**values).check()


def main(argv=None, **defaults):
    """Run a floe from the command line; exit status 2 on bad input.

    Bad input includes what only the packing reveals (too many particles for
    the spacing, a jack with no face particle); nothing is written then.
    """
    from .model import prepare
    from .scenario import run
    argv = sys.argv[1:] if argv is None else argv
    t0 = time.perf_counter()
    try:
        spec = spec_from_args(argv, defaults)
        model = prepare(spec)
    except (ValueError, TypeError) as exc:
        print(f"floe: bad input: {exc}", file=sys.stderr)
        raise SystemExit(2)
    return run(spec, model, model_s=time.perf_counter() - t0)
