"""numpy, wherever this interpreter can load it.

The module needs numpy from Debian (python3-numpy, for /usr/bin/python3). A `python3` earlier on
PATH (pyenv, a venv) often has no numpy of its own; when it is the same CPython ABI as Debian's
(the same extension suffix, e.g. .cpython-311-x86_64-linux-gnu.so), Debian's numpy loads into it,
so it is imported from /usr/lib/python3/dist-packages without putting that folder (and every
other Debian package) on sys.path. Anything else gets an ImportError that says what to install.
"""
import os
import sys
import sysconfig

_DEBIAN_DIST = "/usr/lib/python3/dist-packages"


def _import_debian_numpy():
    suffix = sysconfig.get_config_var("EXT_SUFFIX") or ""
    core = os.path.join(_DEBIAN_DIST, "numpy", "core", "_multiarray_umath" + suffix)
    if not suffix or not os.path.exists(core):
        return None
    sys.path.insert(0, _DEBIAN_DIST)
    try:
        import numpy
    except ImportError:
        return None
    finally:
        sys.path.remove(_DEBIAN_DIST)
    return numpy


try:
    import numpy
except ImportError as e:
    numpy = _import_debian_numpy()
    if numpy is None:
        raise ImportError(f"phasefusion needs numpy ({e}): on Debian, apt-get install python3-numpy and run "
                          f"/usr/bin/python3 (this is {sys.executable})") from e
