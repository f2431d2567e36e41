"""The installed distribution's metadata, read without importing the solver."""

from importlib.metadata import PackageNotFoundError, version as dist_version


def version() -> str:
    """The version of the installed ``shockmix`` distribution ("unknown" when not installed)."""
    try:
        return dist_version("shockmix")
    except PackageNotFoundError:
        return "unknown"
