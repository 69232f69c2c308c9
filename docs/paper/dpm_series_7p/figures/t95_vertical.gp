# vertical t95 per method against gas.pressure (scripts/merge_reports.py). Run `gnuplot t95_vertical.gp` here.
set terminal pngcairo size 800,560
set output 't95_vertical.png'
set xlabel 'gas.pressure'
set ylabel 't95 (s)'
set key outside right
set grid
set logscale x
set title 'vertical mixing time'
plot 't95_vertical.dat' index 0 using 1:2:3 with yerrorlines title 'AH z', 't95_vertical.dat' index 1 using 1:2:3 with yerrorlines title 'ND z', 't95_vertical.dat' index 2 using 1:2:3 with yerrorlines title 'L z', 't95_vertical.dat' index 3 using 1:2:3 with yerrorlines title 'NN z'
