name: t
robot:
  type: planar_flexible_chain
  joints:
    - {hub_inertia: 0.001}
    - {hub_inertia: 0.001}
  links:
    - length: 0.25
      youngs_modulus: 7.1e10
      density: 2700
      section: {in_plane: 0.004, out_of_plane: 0.012}
    - length: 0.25
      elements: 3
      youngs_modulus: 7.1e10
      density: 2700
      section: {area: 4.8e-5, second_moment: 6.4e-11}
start:
  q: [0.1, 0.2]
optimizer: {name: ga, seed: 3, options: {population: 8, generations: 2}}
initial_guess: {via1.q1: 0.1}
