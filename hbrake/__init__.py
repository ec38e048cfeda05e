"""hbrake: models of Mahapatra (2015), plug + regenerative braking of an EV."""

from hbrake._validate import ParameterError

__all__ = ["ParameterError"]
