"""The Python reference controller packaged as an FMI 2 co-simulation FMU with pythonfmu: the
peer baseline of `ris-cosim bench` (one UE: y[1..3], y_time in, where our C FMU has UE 1's
y[1,1..3], y_time[1]; r_hat[1..3], V[m,n] out, as ours). Build: pythonfmu build -f
ris_controller_py.py"""

import numpy as np
from pythonfmu import Fmi2Causality, Fmi2Slave, Fmi2Variability, Real

from ris_predictive_control.controller.ris_controller import RISController

SIZE = 30
# (ris-cosim bench replaces the line above to build one peer per RIS size)


class RISControllerPy(Fmi2Slave):
    author = "ris-predictive-control"
    description = "Python reference RIS controller (peer baseline)"

    def __init__(self, **kwargs):
        super().__init__(**kwargs)
        self.controller = RISController("opa", M=SIZE, N=SIZE)
        self.y = [0.0, 0.0, 0.0]
        self.y_time = 0.0
        self.r_hat = [0.0, 0.0, 0.0]
        self.V = np.zeros(SIZE * SIZE)
        for i in range(3):
            self.register_variable(Real(f"y[{i + 1}]", causality=Fmi2Causality.input,
                                        variability=Fmi2Variability.discrete,
                                        getter=lambda i=i: self.y[i],
                                        setter=lambda v, i=i: self.y.__setitem__(i, v)))
            self.register_variable(Real(f"r_hat[{i + 1}]", causality=Fmi2Causality.output,
                                        variability=Fmi2Variability.discrete,
                                        getter=lambda i=i: self.r_hat[i]))
        self.register_variable(Real("y_time", causality=Fmi2Causality.input,
                                    variability=Fmi2Variability.discrete))
        for m in range(SIZE):
            for n in range(SIZE):
                j = m * SIZE + n
                self.register_variable(Real(f"V[{m + 1},{n + 1}]", causality=Fmi2Causality.output,
                                            variability=Fmi2Variability.discrete,
                                            getter=lambda j=j: float(self.V[j])))

    def do_step(self, current_time, step_size):
        c = self.controller.step(current_time, self.y, self.y_time)
        self.r_hat, self.V = c.r_hat.tolist(), c.V
        return True
