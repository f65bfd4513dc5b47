"""``incline`` subcommands of the DEM engine."""


def register(sub):
    return None
