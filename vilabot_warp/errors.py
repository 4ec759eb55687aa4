"""The one exception the CLI turns into a one-line message and exit status 2."""


class UserError(ValueError):
    """Bad input from the user (a missing file, a NaN pose, an unknown backend, ...).

    Raised with a message that says what was wrong and, where it helps, what to do instead.
    """
