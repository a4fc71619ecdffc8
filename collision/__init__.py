"""Collision checking with python-fcl: state, edge and path validity."""

from collision.checker import CollisionChecker, Contact

__all__ = ["CollisionChecker", "Contact"]
