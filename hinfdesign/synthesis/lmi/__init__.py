"""Full-order LMI synthesis (Gahinet and Apkarian 1994).

- :mod:`~hinfdesign.synthesis.lmi.design`: :func:`lmi_synthesis`, its formulations and frequency scales;
- :mod:`~hinfdesign.synthesis.lmi.sgc`: the LMI program and the controller reconstruction;
- :mod:`~hinfdesign.synthesis.lmi.weight_states`: weight states measured in the LMI, run as a filter by the controller.
"""
