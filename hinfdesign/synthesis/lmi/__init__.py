"""Full-order LMI synthesis (Gahinet and Apkarian 1994).

- :mod:`~hinfdesign.synthesis.lmi.design`: :func:`lmi_synthesis` and the generalized plant;
- :mod:`~hinfdesign.synthesis.lmi.sgc`: the LMI program and the controller reconstruction.
"""
