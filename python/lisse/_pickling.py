"""Pickling and copying for value objects whose state holds closures (a curve reparametrised
onto [0, 1], a profile function): they travel as a new call of their public constructor with
the arguments they were built from, so process pools and Dask can ship them."""
from __future__ import annotations


def _rebuild(cls, args, kwargs):
    return cls(*args, **kwargs)


class ByConstructorArguments:
    """Mixin: remembers the constructor's arguments; pickle, copy.copy and copy.deepcopy call the
    constructor again with them (deepcopy copies them first). The arguments must pickle too:
    curves do, a lambda given as a profile does not."""

    def __new__(cls, *args, **kwargs):
        self = super().__new__(cls)
        self._constructor_arguments = (args, kwargs)
        return self

    def __reduce__(self):
        args, kwargs = self._constructor_arguments
        return (_rebuild, (type(self), args, kwargs))
