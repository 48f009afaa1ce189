"""Saving a figure as hrisk's plot scripts do, with the exit codes hrisk tells apart
(cli/scripts.cpp, draw_plot): 4 the plot cannot be written, 5 no plot format for the
output's extension. Imported by plot_fit.py, plot_grid_study.py and plot_predict.py from their
own folder (installed beside them)."""
import sys


def save(fig, out, dpi, script):
    """Writes `fig` to `out`; returns the script's exit code (0, 4 or 5)."""
    try:
        fig.savefig(out, dpi=dpi)
    except OSError as e:
        print(f"{script}: cannot write the plot: {e.strerror or e}", file=sys.stderr)
        return 4
    except ValueError:  # matplotlib's "Format 'x' is not supported"
        return 5
    return 0
