"""tjhic-drake: Transpose-Jacobian Hybrid Impedance Control on Drake (README.md)."""

import os as _os


def _matplotlib_config_dir() -> None:
    """Points MPLCONFIGDIR at a temporary folder when matplotlib's own
    ($XDG_CONFIG_HOME or ~/.config, /matplotlib) cannot be made, as with a HOME that is
    empty or a file: matplotlib then does the same, but says so in two lines on every
    run, beside the model cache's one warning (tjhic_drake.arms.model_file)."""
    if _os.environ.get("MPLCONFIGDIR"):
        return
    home = _os.environ.get("HOME", "")
    base = _os.environ.get("XDG_CONFIG_HOME") or (_os.path.join(home, ".config")
                                                   if home.strip() else "")
    folder = _os.path.join(base, "matplotlib") if base else ""
    try:
        if folder:
            _os.makedirs(folder, exist_ok=True)
            if _os.access(folder, _os.W_OK):
                return
    except OSError:
        pass
    import tempfile

    _os.environ["MPLCONFIGDIR"] = _os.path.join(tempfile.gettempdir(),
                                                f"tjhic_drake_matplotlib_{_os.getuid()}")


_matplotlib_config_dir()
