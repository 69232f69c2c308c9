# CPU time of one gas step per cell against the cell count, per pressure solver (bench_fluid
# Step3DScaling and Step2DScaling, 2026-12-22, bench/results/fluid.md). From the top folder:
#   gnuplot bench/results/gas_cost_per_cell.gp      -> docs/img/gas_cost_per_cell.png
set terminal pngcairo size 900,600 font ",11" noenhanced
set output "docs/img/gas_cost_per_cell.png"
set logscale xy
set xrange [1000:3e6]
set xlabel "cells"
set ylabel "CPU time per cell and gas step (us)"
set title "Gas step, CFD-DEM settings, converged outer iterations; one thread on 2 shared cores"
set key outside right top
set grid
data = "bench/results/gas_cost_per_cell.dat"
solvers = "pfmg banded ldlt lagged_ldlt cg_ichol smg"
colour(s) = s eq "pfmg" ? 0x9400d3 : s eq "banded" ? 0x009e73 : s eq "ldlt" ? 0x56b4e9 : \
            s eq "lagged_ldlt" ? 0xe69f00 : s eq "cg_ichol" ? 0xd55e00 : 0x555555
plot for [s in solvers] data using ($1 == 3 && strcol(3) eq s ? $2 : 1/0):5 with linespoints pt 7 lw 2 lc rgb colour(s) title "3D ".s, \
     for [s in "pfmg banded ldlt cg_ichol"] data using ($1 == 2 && strcol(3) eq s ? $2 : 1/0):5 with linespoints pt 6 dt 2 lc rgb colour(s) title "2D ".s
