# Iteration-driven forward-speed command (paper eq. 2, stage 1 of the turn task):
# V_x = base + amplitude / (1 + exp(−rate·(iteration − midpoint))) = 1.0 + 1.5/(1 + exp(−0.008 (it − 500)))
name: iteration_sigmoid
vx: {base: 1.0, amplitude: 1.5, rate: 0.008, midpoint: 500.0}
