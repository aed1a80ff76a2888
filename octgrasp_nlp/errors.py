"""Exceptions raised for bad input."""


class InputError(ValueError):
    """A problem, robot, pin or option that cannot be used.

    The message is one line meant for the user; the CLI prints it after
    ``error:`` and exits with code 2.
    """
