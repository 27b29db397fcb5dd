"""What every script in plots/ shares: reading the CSV/JSON a command wrote with errors that
name the file, the line, the column or field and the value; writing a PNG atomically; and
the one way a script reports bad input (a message on stderr, exit status 1).

Not a script: the figure scripts import it (python3 puts plots/ on the path when one of
them runs).
"""
import csv
import json
import math
import os
import stat
import sys
import tempfile

try:
    import matplotlib
except ImportError:
    sys.exit(f"{os.path.basename(sys.argv[0])}: error: {sys.executable} has no matplotlib "
             "(Debian: apt-get install python3-matplotlib; scripts/setup.sh installs it)")
matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
from matplotlib.ticker import FuncFormatter  # noqa: E402


class InputError(Exception):
    """Bad or missing input; the message names the file and what is wrong with it."""


def read_csv(path, columns):
    """The rows of a CSV file as dicts; every name in `columns` must be in the header."""
    try:
        with open(regular_file(path), newline="") as f:
            reader = csv.DictReader(f)
            header = reader.fieldnames or []
            missing = [c for c in columns if c not in header]
            if missing:
                raise InputError(f"{path}: missing column(s) {', '.join(missing)} "
                                 f"(header: {','.join(header) or 'empty'})")
            rows = []
            for row in reader:
                if None in row or any(v is None for v in row.values()):
                    raise InputError(f"{path}:{reader.line_num}: {len(header)} fields expected")
                row["_line"] = reader.line_num
                rows.append(row)
    except OSError as e:
        raise InputError(f"{path}: cannot read ({e.strerror})") from None
    except (csv.Error, UnicodeDecodeError) as e:
        raise InputError(f"{path}: not a CSV file ({e})") from None
    if not rows:
        raise InputError(f"{path}: no rows")
    return rows


def number(path, row, column, empty_ok=False):
    """The value of `column` in `row` as a float (None for an empty field when empty_ok)."""
    text = row[column].strip()
    if text == "" and empty_ok:
        return None
    try:
        value = float(text)
    except ValueError:
        value = math.nan
    if not math.isfinite(value):
        raise InputError(f"{path}:{row['_line']}: column {column} = '{text}' is not a finite "
                         "number")
    return value


def regular_file(path):
    """`path` when it is a regular file; a FIFO blocked the reader for ever (hostile input)."""
    try:
        mode = os.stat(path).st_mode
    except OSError as e:
        raise InputError(f"{path}: cannot read ({e.strerror})") from None
    if not stat.S_ISREG(mode):
        raise InputError(f"{path}: not a regular file")
    return path


def _unique_keys(pairs):
    """A JSON object that names a key twice is an error (json keeps the last without a word)."""
    out = {}
    for key, value in pairs:
        if key in out:
            raise InputError(f"key '{key[:40]}' appears twice in one object")
        out[key] = value
    return out


def read_json(path):
    try:
        with open(regular_file(path)) as f:
            return json.load(f, object_pairs_hook=_unique_keys)
    except OSError as e:
        raise InputError(f"{path}: cannot read ({e.strerror})") from None
    except InputError as e:
        raise InputError(f"{path}: {e}") from None
    except (json.JSONDecodeError, UnicodeDecodeError) as e:
        raise InputError(f"{path}: not valid JSON ({e})") from None
    except (RecursionError, ValueError) as e:  # nested too deep; an integer of 5000 digits
        raise InputError(f"{path}: not a result file this script reads ({type(e).__name__})") \
            from None


def field(path, obj, *keys, kind=(int, float)):
    """obj[k1][k2]...: present and of the given type(s), else an error naming the field."""
    value = obj
    for i, key in enumerate(keys):
        name = ".".join(str(k) for k in keys[:i + 1])
        if isinstance(key, int):
            if not isinstance(value, list) or key >= len(value):
                raise InputError(f"{path}: field {name} is missing")
        elif not isinstance(value, dict) or key not in value:
            raise InputError(f"{path}: field {name} is missing")
        value = value[key]
    name = ".".join(str(k) for k in keys)
    kinds = kind if isinstance(kind, tuple) else (kind,)
    if not isinstance(value, kinds) or (isinstance(value, bool) and bool not in kinds):
        raise InputError(f"{path}: field {name} = {value!r} is not a "
                         f"{' or '.join(k.__name__ for k in kinds)}")
    if isinstance(value, float) and not math.isfinite(value):
        raise InputError(f"{path}: field {name} = {value!r} is not finite")
    return value


def rate(path, obj, *keys):
    """field(...) that must be a share in [0, 1] (a rate of 1e308 drew "avoid inf%")."""
    value = field(path, obj, *keys)
    if not 0 <= value <= 1:
        raise InputError(f"{path}: field {'.'.join(str(k) for k in keys)} = {value!r} is not a "
                         "rate in [0, 1]")
    return value


def log_y(ax):
    """A logarithmic y axis labelled in plain numbers (0.2, 0.3, 0.5, 1, 2)."""
    ax.set_yscale("log")
    ax.yaxis.set_major_formatter(FuncFormatter(lambda v, _: f"{v:g}"))
    # Minor ticks: label 2, 3 and 5 of each decade only, so the labels never crowd.
    ax.yaxis.set_minor_formatter(FuncFormatter(
        lambda v, _: f"{v:g}" if f"{v:.0e}"[0] in "235" else ""))


def save(fig, directory, name, dpi=110):
    """Writes the figure to directory/name atomically (a temporary file beside it, renamed)."""
    out = os.path.join(directory, name)
    fd, tmp = tempfile.mkstemp(prefix="." + name + ".", suffix=".png", dir=directory)
    os.close(fd)
    umask = os.umask(0)
    os.umask(umask)
    os.chmod(tmp, 0o666 & ~umask)  # mkstemp makes it 0600; a figure is as readable as the CSV
    try:
        fig.savefig(tmp, dpi=dpi, bbox_inches="tight")
        os.replace(tmp, out)  # a reader never sees half a PNG
    finally:
        if os.path.exists(tmp):
            os.unlink(tmp)
        plt.close(fig)
    print(f"wrote {out}")


def run(main, doc):
    """The scripts' entry point: main(RESULTS_DIR); bad input exits 1 with its message."""
    if len(sys.argv) != 2 or sys.argv[1].startswith("-"):
        sys.exit(doc)
    directory = sys.argv[1]
    prog = os.path.basename(sys.argv[0])
    if not os.path.isdir(directory):
        print(f"{prog}: error: {directory}: not a folder", file=sys.stderr)
        sys.exit(1)
    try:
        main(directory)
    except InputError as e:
        print(f"{prog}: error: {e}", file=sys.stderr)
        sys.exit(1)
    except (ArithmeticError, ValueError, RecursionError, MemoryError) as e:
        # Values the checks let through but no figure can be drawn from (an arena of 1e308,
        # an image too large): one line naming the folder, not matplotlib's traceback.
        print(f"{prog}: error: {directory}: cannot draw these inputs ({type(e).__name__}: "
              f"{str(e)[:200]})", file=sys.stderr)
        sys.exit(1)
