description: "Release and spall in a closed box (1D planar, 20 mm, 200 cells, reflective walls, 10 us): a 4 mm core of copper shocked to 100 GPa (its Hugoniot density 12500 kg/m^3, Us = c0 + s up: up = 1.96 km/s) in copper holding graphite inclusions (5 % by mass) beyond 2 mm of the core, graphite -> diamond as in dupont-cylinder. The core releases into the composite (a 40-50 GPa shock that converts the graphite); the release waves meet at its centre in tension beyond copper's spall strength (1.35 GPa) and a void opens; the waves ring between the walls, opening and closing voids. Mass and energy are conserved to round-off. See docs/numerics.md, 'Tension, spall and the void'."
grid: {cells: [200], lower: [0.0], upper: [0.02]}
materials:
  # spall strength: polycrystalline copper in plate impact (Escobedo et al., J. Appl. Phys. 110, 033513, 2011)
  copper: {eos: mie_gruneisen, preset: copper, spall_strength: 1.35e9}
  graphite: {eos: graphite}
  diamond: {eos: diamond}
initial:
  - {material: copper, rho: 8930.0, p: 1.0e5}
  - {material: copper, rho: 12500.0, p: 1.0e11, region: {box: {lower: [0.008], upper: [0.012]}}}
# the inclusions keep 2 mm off the core: graphite at 2266 kg/m^3 cannot start at 100 GPa (its energy there
# lies outside the graphite EOS), and a cell at the core's edge holding a small share of graphite heats it
# beyond the carbon EOS's range in the first steps of the release (docs/numerics.md)
inclusions:
  - {material: graphite, volume_fraction: 0.17178, per_cell: 4, rho: 2266.0, region: {box: {lower: [0.0], upper: [0.006]}}}
  - {material: graphite, volume_fraction: 0.17178, per_cell: 4, rho: 2266.0, region: {box: {lower: [0.014], upper: [0.02]}}}
phase_diagrams:
  - {type: graphite_diamond, from: graphite, to: diamond, boundary: berman_simon, overpressure: 2.4e10}
boundaries: {x: [reflective, reflective]}
numerics: {artificial_viscosity: {a: 0.9, b: 0.5}}
run: {t_end: 1.0e-5, cfl: 0.4}
output:
  fields: [rho, u, p, alpha, Y, mass]
  times: [1.0e-6, 2.0e-6, 3.0e-6, 4.0e-6, 5.0e-6, 6.0e-6, 7.0e-6, 8.0e-6, 9.0e-6]
