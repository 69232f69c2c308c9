set terminal pngcairo size 800,560 font "sans,11"
set output ARG2
set logscale x 2
set xrange [0.7:90]
set yrange [0:14]
set xlabel "operating pressure (bar)"
set ylabel "mean t95 over the four methods, eq. (25) (s)"
set key top right
set title "Two-fluid model, 2D paper bed, 4 s runs, three seeds per pressure (bars: min-max)"
plot ARG1 u ($1*0.96):2:3:4 w yerrorlines lw 2 pt 7 title "bedmix vertical", \
     ARG1 u ($1*1.04):5:6:7 w yerrorlines lw 2 pt 5 title "bedmix horizontal", \
     '-' u 1:2 w p pt 9 ps 2 lc rgb "black" title "paper vertical (Table 1)", \
     '-' u 1:2 w p pt 11 ps 2 lc rgb "gray30" title "paper horizontal (Table 2)"
2 1.93
32 1.69
e
2 2.21
32 1.52
e
