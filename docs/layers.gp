set terminal pngcairo size 1240,1198 font "DejaVu Sans,10"
set output ARG1
unset border; unset tics; unset key
set lmargin 0; set rmargin 0; set tmargin 0; set bmargin 0
set xrange [0:1240]; set yrange [1198:0]
set label "qrl: the layers of the tree (tools/layers.py draws it from the includes; flow from top to bottom, no include upward)" at 20,20 left font "DejaVu Sans,11" tc rgb "#333333" noenhanced front
set object 1 rect from 170,40 to 810,132 fc rgb "#e8f0fa" fs solid 1.0 border lc rgb "#2b5d8a" lw 1.5 back
set label "common   src/common/" at 180,56 left font "DejaVu Sans Bold,12" tc rgb "#333333" noenhanced front
set label "timings and number text (header only)" at 180,73 left font "DejaVu Sans,9" tc rgb "#333333" noenhanced front
set label "bytes, enum_names, interrupt, text" at 180,85 left font "DejaVu Sans,9" tc rgb "#555555" noenhanced front
set label "public: qrl/error.hpp, qrl/names.hpp, qrl/version.hpp" at 180,97 left font "DejaVu Sans,9" tc rgb "#555555" noenhanced front
set object 2 rect from 170,154 to 810,246 fc rgb "#e8f0fa" fs solid 1.0 border lc rgb "#2b5d8a" lw 1.5 back
set label "geometry   src/geometry/" at 180,170 left font "DejaVu Sans Bold,12" tc rgb "#333333" noenhanced front
set label "FCC sites, displacement sampler, random streams" at 180,187 left font "DejaVu Sans,9" tc rgb "#333333" noenhanced front
set label "displacement, fcc, parameters" at 180,199 left font "DejaVu Sans,9" tc rgb "#555555" noenhanced front
set label "public: qrl/lattice_parameters.hpp" at 180,211 left font "DejaVu Sans,9" tc rgb "#555555" noenhanced front
set label "uses: common" at 180,223 left font "DejaVu Sans,9" tc rgb "#555555" noenhanced front
set object 3 rect from 170,268 to 810,360 fc rgb "#e8f0fa" fs solid 1.0 border lc rgb "#2b5d8a" lw 1.5 back
set label "network   src/network/" at 180,284 left font "DejaVu Sans Bold,12" tc rgb "#333333" noenhanced front
set label "Network as plain data, validation, the network file, spring connection" at 180,301 left font "DejaVu Sans,9" tc rgb "#333333" noenhanced front
set label "connectivity, disjoint_sets, network, network_io, network_source, network_transform, springs," at 180,313 left font "DejaVu Sans,9" tc rgb "#555555" noenhanced front
set label "validate" at 180,325 left font "DejaVu Sans,9" tc rgb "#555555" noenhanced front
set label "public: qrl/lattice.hpp, qrl/network.hpp, qrl/network_io.hpp" at 180,337 left font "DejaVu Sans,9" tc rgb "#555555" noenhanced front
set label "uses: common, geometry" at 180,349 left font "DejaVu Sans,9" tc rgb "#555555" noenhanced front
set object 4 rect from 170,382 to 810,474 fc rgb "#e8f0fa" fs solid 1.0 border lc rgb "#2b5d8a" lw 1.5 back
set label "export   src/export/" at 180,398 left font "DejaVu Sans Bold,12" tc rgb "#333333" noenhanced front
set label "exporters of a network: LAMMPS data, extended XYZ, VTK" at 180,415 left font "DejaVu Sans,9" tc rgb "#333333" noenhanced front
set label "export_common, export_lammps, export_vtk, export_xyz" at 180,427 left font "DejaVu Sans,9" tc rgb "#555555" noenhanced front
set label "public: qrl/export.hpp" at 180,439 left font "DejaVu Sans,9" tc rgb "#555555" noenhanced front
set label "uses: common, network" at 180,451 left font "DejaVu Sans,9" tc rgb "#555555" noenhanced front
set object 5 rect from 170,496 to 810,588 fc rgb "#e8f0fa" fs solid 1.0 border lc rgb "#2b5d8a" lw 1.5 back
set label "mechanics   src/mechanics/" at 180,512 left font "DejaVu Sans Bold,12" tc rgb "#333333" noenhanced front
set label "each spring kind's terms; energy, forces, virial; H, Ξ, B at the reference" at 180,529 left font "DejaVu Sans,9" tc rgb "#333333" noenhanced front
set label "energy, linear_response, spring_system, spring_terms" at 180,541 left font "DejaVu Sans,9" tc rgb "#555555" noenhanced front
set label "uses: common, linalg, network" at 180,553 left font "DejaVu Sans,9" tc rgb "#555555" noenhanced front
set object 6 rect from 170,610 to 810,702 fc rgb "#e8f0fa" fs solid 1.0 border lc rgb "#2b5d8a" lw 1.5 back
set label "stiffness   src/stiffness/" at 180,626 left font "DejaVu Sans Bold,12" tc rgb "#333333" noenhanced front
set label "static C with its error estimate, also across ranks; dynamic, nonlinear, finite-strain checks" at 180,643 left font "DejaVu Sans,9" tc rgb "#333333" noenhanced front
set label "brief_report, distributed_stiffness, dynamic_relaxation, finite_strain, fracture," at 180,655 left font "DejaVu Sans,9" tc rgb "#555555" noenhanced front
set label "lattice_partition, load_cases, memory_estimate, nonlinear_stiffness, petsc_stiffness," at 180,667 left font "DejaVu Sans,9" tc rgb "#555555" noenhanced front
set label "solver_choice, static_evidence, static_stiffness, stiffness_bytes" at 180,679 left font "DejaVu Sans,9" tc rgb "#555555" noenhanced front
set label "public: qrl/cross_checks.hpp, qrl/fracture.hpp, qrl/memory.hpp, qrl/stiffness.hpp" at 180,691 left font "DejaVu Sans,9" tc rgb "#555555" noenhanced front
set object 7 rect from 170,724 to 810,816 fc rgb "#e8f0fa" fs solid 1.0 border lc rgb "#2b5d8a" lw 1.5 back
set label "io   src/io/" at 180,740 left font "DejaVu Sans Bold,12" tc rgb "#333333" noenhanced front
set label "the network file of a run (read and checked), the fracture outputs" at 180,757 left font "DejaVu Sans,9" tc rgb "#333333" noenhanced front
set label "fracture_output, network_file" at 180,769 left font "DejaVu Sans,9" tc rgb "#555555" noenhanced front
set label "uses: common, elasticity, network, export, mechanics, stiffness" at 180,781 left font "DejaVu Sans,9" tc rgb "#555555" noenhanced front
set object 8 rect from 170,838 to 810,930 fc rgb "#e8f0fa" fs solid 1.0 border lc rgb "#2b5d8a" lw 1.5 back
set label "studies   src/studies/" at 180,854 left font "DejaVu Sans Bold,12" tc rgb "#333333" noenhanced front
set label "realizations in parallel, sweeps, calibration and the tools' studies, with their tables" at 180,871 left font "DejaVu Sans,9" tc rgb "#333333" noenhanced front
set label "benchmark, calibration, convergence_study, cross_check, crossings, dynamic_history_csv, ensemble," at 180,883 left font "DejaVu Sans,9" tc rgb "#555555" noenhanced front
set label "extended_precision, extreme_cases, indexed_runs, result_bytes, strength_study, sweep, sweep_csv" at 180,895 left font "DejaVu Sans,9" tc rgb "#555555" noenhanced front
set label "public: qrl/calibration.hpp, qrl/ensemble.hpp, qrl/qrl.hpp, qrl/sweep.hpp" at 180,907 left font "DejaVu Sans,9" tc rgb "#555555" noenhanced front
set label "uses: common, elasticity, linalg, parallel, geometry, network, mechanics, stiffness" at 180,919 left font "DejaVu Sans,9" tc rgb "#555555" noenhanced front
set object 9 rect from 170,952 to 810,1044 fc rgb "#f2f2f2" fs solid 1.0 border lc rgb "#2b5d8a" lw 1.5 dashtype 2 back
set label "app   src/app/" at 180,968 left font "DejaVu Sans Bold,12" tc rgb "#333333" noenhanced front
set label "tools only, not installed: options, main(), output files, memory, JSON, gnuplot" at 180,985 left font "DejaVu Sans,9" tc rgb "#333333" noenhanced front
set label "atomic_file, child_process, cli_numbers, gnuplot, json_report, option_groups, output_paths," at 180,997 left font "DejaVu Sans,9" tc rgb "#555555" noenhanced front
set label "process_startup, resources, stiffness_options, table, tool_main" at 180,1009 left font "DejaVu Sans,9" tc rgb "#555555" noenhanced front
set label "uses: common, elasticity, linalg, parallel, geometry, network, stiffness, studies" at 180,1021 left font "DejaVu Sans,9" tc rgb "#555555" noenhanced front
set object 10 rect from 170,1066 to 810,1158 fc rgb "#f2f2f2" fs solid 1.0 border lc rgb "#2b5d8a" lw 1.5 back
set label "tools" at 180,1082 left font "DejaVu Sans Bold,12" tc rgb "#333333" noenhanced front
set label "shells: parse, call the library, write; their own reports in tools/NAME/" at 180,1099 left font "DejaVu Sans,9" tc rgb "#333333" noenhanced front
set label "qrl_bench, bench_run, bench_table, bench_targets, qrl_bench_lattice, qrl_calibrate," at 180,1111 left font "DejaVu Sans,9" tc rgb "#555555" noenhanced front
set label "qrl_convergence, convergence_plot, convergence_table, qrl_extreme, extreme_report, qrl_fracture," at 180,1123 left font "DejaVu Sans,9" tc rgb "#555555" noenhanced front
set label "fracture_report, qrl_stiffness, qrl_strength, strength_report, qrl_sweep, sweep_plot," at 180,1135 left font "DejaVu Sans,9" tc rgb "#555555" noenhanced front
set label "sweep_report" at 180,1147 left font "DejaVu Sans,9" tc rgb "#555555" noenhanced front
set object 11 rect from 840,154 to 1230,246 fc rgb "#e8f0fa" fs solid 1.0 border lc rgb "#2b5d8a" lw 1.5 back
set label "parallel   src/parallel/" at 850,170 left font "DejaVu Sans Bold,12" tc rgb "#333333" noenhanced front
set label "the MPI ranks of a run (trivial without MPI)" at 850,187 left font "DejaVu Sans,9" tc rgb "#333333" noenhanced front
set label "ranks" at 850,199 left font "DejaVu Sans,9" tc rgb "#555555" noenhanced front
set object 12 rect from 840,496 to 1230,588 fc rgb "#e8f0fa" fs solid 1.0 border lc rgb "#2b5d8a" lw 1.5 back
set label "linalg   src/linalg/" at 850,512 left font "DejaVu Sans Bold,12" tc rgb "#333333" noenhanced front
set label "block Hessian, block CG, preconditioners, CHOLMOD" at 850,529 left font "DejaVu Sans,9" tc rgb "#333333" noenhanced front
set label "block_cg, block_sparse, cholmod_factor, preconditioner" at 850,541 left font "DejaVu Sans,9" tc rgb "#555555" noenhanced front
set label "public: qrl/ordering.hpp" at 850,553 left font "DejaVu Sans,9" tc rgb "#555555" noenhanced front
set label "uses: common" at 850,565 left font "DejaVu Sans,9" tc rgb "#555555" noenhanced front
set object 13 rect from 840,838 to 1230,930 fc rgb "#e8f0fa" fs solid 1.0 border lc rgb "#2b5d8a" lw 1.5 back
set label "elasticity   src/elasticity/" at 850,854 left font "DejaVu Sans Bold,12" tc rgb "#333333" noenhanced front
set label "moduli of a C: cubic constants, η, E, ν, bounds, statistics" at 850,871 left font "DejaVu Sans,9" tc rgb "#333333" noenhanced front
set label "moduli, root_finding, statistics, voigt" at 850,883 left font "DejaVu Sans,9" tc rgb "#555555" noenhanced front
set label "public: qrl/elasticity.hpp" at 850,895 left font "DejaVu Sans,9" tc rgb "#555555" noenhanced front
set label "uses: common" at 850,907 left font "DejaVu Sans,9" tc rgb "#555555" noenhanced front
set arrow from 490.0,132 to 490.0,154 head size 7,25 filled lc rgb "#2b5d8a" lw 1.5
set arrow from 490.0,246 to 490.0,268 head size 7,25 filled lc rgb "#2b5d8a" lw 1.5
set arrow from 490.0,360 to 490.0,382 head size 7,25 filled lc rgb "#2b5d8a" lw 1.5
set arrow from 490.0,474 to 490.0,496 head size 7,25 filled lc rgb "#2b5d8a" lw 1.5
set arrow from 490.0,588 to 490.0,610 head size 7,25 filled lc rgb "#2b5d8a" lw 1.5
set arrow from 490.0,702 to 490.0,724 head size 7,25 filled lc rgb "#2b5d8a" lw 1.5
set arrow from 490.0,816 to 490.0,838 head size 7,25 filled lc rgb "#2b5d8a" lw 1.5
set arrow from 490.0,930 to 490.0,952 head size 7,25 filled lc rgb "#2b5d8a" lw 1.5
set arrow from 490.0,1044 to 490.0,1066 head size 7,25 filled lc rgb "#2b5d8a" lw 1.5
set label "used by: app, stiffness, studies, tools" at 840,258 left font "DejaVu Sans,8" tc rgb "#555555" noenhanced front
set label "used by: app, mechanics, stiffness, studies, tools" at 840,600 left font "DejaVu Sans,8" tc rgb "#555555" noenhanced front
set label "used by: app, io, stiffness, studies, tools" at 840,942 left font "DejaVu Sans,8" tc rgb "#555555" noenhanced front
plot NaN notitle
