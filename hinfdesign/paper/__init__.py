"""The paper's design, Boulet and Hayward Section 4: the plant G = 1/(I_hat s^2) (Eq. 11), the weight W (Eq. 20),
the closed-form optimum and lead controller (Eqs. 21-22), the servo PID (Eqs. 12-17) and the baseline PD."""
