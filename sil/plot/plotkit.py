"""What every plot script shares (sil/plot and trainer/plot): matplotlib
without a display, or a one-line reason and exit code 3."""
import sys

EXIT_NO_MATPLOTLIB = 3


def pyplot(prog):
    """matplotlib.pyplot on the Agg backend, or None after saying why on stderr."""
    try:
        import matplotlib
        matplotlib.use("Agg")
        import matplotlib.pyplot as plt
    except ImportError as e:
        print(f"{prog}: matplotlib not importable ({e})", file=sys.stderr)
        return None
    return plt
