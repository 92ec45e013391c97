"""Analysis and design over a range of true inertias: the interval type, the closed-form envelope of the
weighted sensitivity over I, exact worst-case analysis, the convex robust Youla design and fixed-structure tuning."""
