# Vertical Lacey index, the paper's variance (eqs 18-21) against the particle-weighted one, and NN,
# at 8, 16 and 64 bar (TFM, 4 s). Data: lacey_z_variants.csv (bedmix mix --lacey paper|corrected on
# the tracer dumps). Run `gnuplot lacey_z_variants.gp` here.
set terminal pngcairo size 900,520
set output 'lacey_z_variants.png'
set datafile separator ','
set xlabel 'time (s)'; set ylabel 'mixing index, vertical'
set key bottom right; set grid; set yrange [0:1.05]
set title 'TFM: the paper-variance Lacey levels off as the bed expands; particle-weighted Lacey and NN do not'
plot 'lacey_z_variants.csv' using ($1==64e5?$2:1/0):3 with lines lw 2 lc rgb '#9400d3' title 'Lacey paper, 64 bar', \
     '' using ($1==64e5?$2:1/0):4 with lines lw 2 lc rgb '#009e73' title 'Lacey weighted, 64 bar', \
     '' using ($1==64e5?$2:1/0):5 with lines lw 1 lc rgb '#56b4e9' title 'NN, 64 bar', \
     '' using ($1==16e5?$2:1/0):3 with lines lw 1 dt 2 lc rgb '#9400d3' title 'Lacey paper, 16 bar', \
     '' using ($1==16e5?$2:1/0):4 with lines lw 1 dt 2 lc rgb '#009e73' title 'Lacey weighted, 16 bar', \
     0.95 with lines dt 3 lc rgb 'gray' title 'M = 0.95'
