"""The one exception type for bad user input: its message is a single line naming the problem."""


class InputError(ValueError):
    """Bad input (unknown robot, malformed file, impossible config value, corrupt checkpoint)."""
