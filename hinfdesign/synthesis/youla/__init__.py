"""Youla-parameter synthesis: coprime factors, a Laguerre basis, and a convex program (SOCP or KYP LMI).

- :mod:`~hinfdesign.synthesis.youla.design`: :func:`youla_synthesis`, the affine maps and the controller;
- :mod:`~hinfdesign.synthesis.youla.socp`: the frequency-grid SOCP with cutting planes;
- :mod:`~hinfdesign.synthesis.youla.kyp`: the bounded-real (KYP) LMI.
"""
