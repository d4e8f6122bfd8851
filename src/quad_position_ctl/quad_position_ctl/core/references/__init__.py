"""Reference trajectories of the position loop, one file per reference."""

from .base import REFERENCES, Reference, make_reference

__all__ = ['REFERENCES', 'Reference', 'make_reference']
