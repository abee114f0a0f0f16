"""The one exception of the bag subpackage."""


class BagError(Exception):
    """A path that is not a (readable, complete) bag, or a bag operation refused; one line for the user."""
