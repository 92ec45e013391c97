"""Numerical ground: polynomials and the frequency scale, coprime factors over RH-infinity, Laguerre bases,
the independent H-infinity norm certifier and balanced-truncation model reduction."""
