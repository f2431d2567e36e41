description: "The dupont-cylinder scene in 2D axisymmetric (r, z) geometry, 60 x 120 cells of 0.5 mm, 60 mm long, detonated at the end z = 0: the detonation runs along the TNT tube and drives an oblique converging shock into the copper core holding graphite inclusions (5 % by mass); 6.2 us (it runs on past the axis reflection, where the copper spalls: --set run.t_end=1.2e-5 for 12 us, about 4 times as long; docs/dupont.md). Probes on the axis and at mid-radius 30 mm from the initiated end. See docs/dupont.md."
grid: {geometry: axisymmetric, cells: [60, 120], lower: [0.0, 0.0], upper: [0.03, 0.06]}
materials:
  # spall strength 1.35 GPa: polycrystalline copper in plate impact (Escobedo et al., J. Appl. Phys. 110, 033513, 2011);
  # beyond it the copper fails and a void opens (docs/numerics.md, "Tension, spall and the void")
  copper: {eos: mie_gruneisen, preset: copper, spall_strength: 1.35e9}
  graphite: {eos: graphite}
  diamond: {eos: diamond}
  # unreacted TNT: stiffened gas with gamma = Grueneisen + 1 = 3 and p_inf = rho0 c0^2 / gamma for
  # the bulk sound speed c0 = 2390 m/s of cast TNT (LASL Shock Hugoniot Data, Marsh 1980: Us = 2.39 + 2.05 up km/s);
  # q makes e(rho0, 1e5 Pa) = E0/rho0 = 7.0e9/1630 J/kg, the chemical energy the burn hands to the products
  tnt: {eos: stiffened_gas, gamma: 3.0, p_inf: 3.1035743e9, q: 1.4383979e6}
  products: {eos: jwl, preset: tnt}
  air: {eos: ideal_gas, gamma: 1.4, cv: 717.5}
initial:
  - {material: copper, rho: 8930.0, p: 1.0e5}
  - {material: tnt, rho: 1630.0, p: 1.0e5, region: {box: {lower: [0.01, 0.0], upper: [0.02, 0.06]}}}
  - {material: air, rho: 1.2, p: 1.0e5, region: {box: {lower: [0.02, 0.0], upper: [0.03, 0.06]}}}
inclusions:
  - {material: graphite, volume_fraction: 0.17178, per_cell: 4, rho: 2266.0, region: {box: {lower: [0.0, 0.0], upper: [0.01, 0.06]}}}
phase_diagrams:
  - {type: graphite_diamond, from: graphite, to: diamond, boundary: berman_simon, overpressure: 2.4e10}
sources:
  - {type: programmed_burn, material: tnt, products: products, plane: {point: [0.0, 0.0], normal: [0.0, 1.0]}}
boundaries: {x: [reflective, transmissive], y: [reflective, reflective]}
closure: {rule: pressure_relaxation}
# expansion 0.5: the linear term of the acoustic Riemann solver on expanding faces (docs/numerics.md,
# "Grid-scale modes"): it damps the odd-even mode that the inclusions' deposit drives in the spalled
# copper (without it the 1D scene at 4800 cells stops at 4.4 us; docs/dupont.md, "The spalled core at fine cells")
numerics: {artificial_viscosity: {a: 0.9, b: 0.5, expansion: 0.5}}
run: {t_end: 6.2e-6, cfl: 0.4}
output:
  fields: [rho, u, v, p, alpha, Y, mass]
  times: [2.0e-6, 4.0e-6, 5.0e-6, 6.0e-6]
  probes:
    - {name: axis, point: [0.0, 0.03]}
    - {name: mid-radius, point: [0.005, 0.03]}
