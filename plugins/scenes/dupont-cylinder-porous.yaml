description: "dupont-cylinder-kinetic (Arrhenius conversion) with a porous graphite: the pressed graphite-copper compact's pores given to the graphite as a P-alpha compaction model (Herrmann 1969) around the graphite EOS, alpha0 = 1.15, crushing from 0.1 to 2 GPa (assumed values, docs/dupont.md); 5 % graphite by mass as in the solid scene (19.26 % by volume, bulk density 1970.4 kg/m^3). The p dV work of the pores heats the graphite. See docs/dupont.md, Variants."
grid: {geometry: cylindrical, cells: [600], lower: [0.0], upper: [0.03]}
materials:
  # spall strength 1.35 GPa: polycrystalline copper in plate impact (Escobedo et al., J. Appl. Phys. 110, 033513, 2011);
  # beyond it the copper fails and a void opens (docs/numerics.md, "Tension, spall and the void")
  copper: {eos: mie_gruneisen, preset: copper, spall_strength: 1.35e9}
  # the compact's porosity in the graphite (P-alpha, plugins/eos/p_alpha.py). ASSUMED values, no measured crush
  # curve of a pressed graphite-copper compact being at hand: alpha0 = 1.15 (a cold-pressed powder compact at
  # 87 % of its solid density); pe = 0.1 GPa, about the pressure that pressed the compact, below which its pores
  # hold (elastic); ps = 2 GPa, fully dense, well below the 30 GPa conversion onset (docs/dupont.md, "Porosity")
  graphite: {eos: p_alpha, solid: {eos: graphite}, alpha0: 1.15, pe: 1.0e8, ps: 2.0e9}
  diamond: {eos: diamond}
  # unreacted TNT: stiffened gas with gamma = Grueneisen + 1 = 3 and p_inf = rho0 c0^2 / gamma for
  # the bulk sound speed c0 = 2390 m/s of cast TNT (LASL Shock Hugoniot Data, Marsh 1980: Us = 2.39 + 2.05 up km/s);
  # q makes e(rho0, 1e5 Pa) = E0/rho0 = 7.0e9/1630 J/kg, the chemical energy the burn hands to the products
  tnt: {eos: stiffened_gas, gamma: 3.0, p_inf: 3.1035743e9, q: 1.4383979e6}
  products: {eos: jwl, preset: tnt}
  air: {eos: ideal_gas, gamma: 1.4, cv: 717.5}
initial:
  - {material: copper, rho: 8930.0, p: 1.0e5}
  - {material: tnt, rho: 1630.0, p: 1.0e5, region: {annulus: {center: [0.0], inner: 0.01, outer: 0.02}}}
  - {material: air, rho: 1.2, p: 1.0e5, region: {annulus: {center: [0.0], inner: 0.02, outer: 0.03}}}
inclusions:
  # bulk density 2266 / 1.15; the volume fraction keeps 5 % graphite by mass: vf / (1 - vf) = (0.05 / 0.95) 8930 / 1970.4348
  - {material: graphite, volume_fraction: 0.19259, per_cell: 4, rho: 1970.4348, region: {sphere: {center: [0.0], radius: 0.01}}}
phase_diagrams:
  - type: graphite_diamond
    from: graphite
    to: diamond
    boundary: berman_simon
    overpressure: 2.4e10
    # Arrhenius kinetics (DeCarli, MRS Proc. 383, 21, 1995: shock synthesis of cubic diamond is thermally
    # activated nucleation and growth): Ea 728 kJ/mol (assumed: the {110} graphitization barrier of Davies &
    # Evans, Proc. R. Soc. A 328, 413, 1972); A = 1e25 1/s sets 1 us at 2000 K (the time scale of the ~1 us
    # explosive shocks of DeCarli & Jamieson 1961): a calibrated choice, not a measured rate (docs/dupont.md, "Variants")
    kinetics: {prefactor: 1.0e25, activation_energy: 7.28e5}
sources:
  - {type: programmed_burn, material: tnt, products: products, plane: {point: [0.02], normal: [1.0]}}
boundaries: {x: [reflective, transmissive]}
closure: {rule: pressure_relaxation}
# expansion 0.5: the linear term of the acoustic Riemann solver on expanding faces (docs/numerics.md,
# "Grid-scale modes"): it damps the odd-even mode that the inclusions' deposit drives in the spalled
# copper (without it the 1D scene at 4800 cells stops at 4.4 us; docs/dupont.md, "The spalled core at fine cells")
numerics: {artificial_viscosity: {a: 0.9, b: 0.5, expansion: 0.5}}
# conversions that find no admissible state of the new phase (graphite beyond its EOS domain: hot, or
# compressed past 4079 kg/m^3, near the axis) keep the particle's phases and are counted, not rejected
run: {t_end: 5.0e-6, cfl: 0.4, on_anomaly: warn}
output:
  fields: [rho, u, p, alpha, Y, mass]
  times: [0.25e-6, 0.5e-6, 0.75e-6, 1.0e-6, 1.25e-6, 1.5e-6, 1.75e-6, 2.0e-6, 2.25e-6, 2.5e-6, 2.75e-6, 3.0e-6, 3.25e-6, 3.5e-6, 3.75e-6, 4.0e-6, 4.25e-6, 4.5e-6, 4.75e-6]
  probes:
    - {name: axis, point: [0.0]}
    - {name: mid-radius, point: [0.005]}
