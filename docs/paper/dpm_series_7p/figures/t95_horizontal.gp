# horizontal t95 per method against gas.pressure (scripts/merge_reports.py). Run `gnuplot t95_horizontal.gp` here.
set terminal pngcairo size 800,560
set output 't95_horizontal.png'
set xlabel 'gas.pressure'
set ylabel 't95 (s)'
set key outside right
set grid
set logscale x
set title 'horizontal mixing time'
plot 't95_horizontal.dat' index 0 using 1:2:3 with yerrorlines title 'ND x', 't95_horizontal.dat' index 1 using 1:2:3 with yerrorlines title 'AH x', 't95_horizontal.dat' index 2 using 1:2:3 with yerrorlines title 'L x', 't95_horizontal.dat' index 3 using 1:2:3 with yerrorlines title 'NN x', 't95_horizontal.dat' index 4 using 1:2:3 with yerrorlines title 'AH y', 't95_horizontal.dat' index 5 using 1:2:3 with yerrorlines title 'NN y', 't95_horizontal.dat' index 6 using 1:2:3 with yerrorlines title 'ND y', 't95_horizontal.dat' index 7 using 1:2:3 with yerrorlines title 'L y'
