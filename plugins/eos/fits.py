"""Fits of simple EOS to a real fluid: moved to :mod:`shockmix.validation.fits` (a public
tool module of the plugin API); this name stays for existing callers."""

from shockmix.validation.fits import stiffened_gas_fit

__all__ = ["stiffened_gas_fit"]
