# Written by armtune; rerun with: gnuplot convergence.gp
set terminal pngcairo size 1000,600 noenhanced font 'Sans,10'
set output 'convergence.png.tmp'
set datafile separator ','
set grid
set logscale y
set key top right
set title 'PUMA 560, the real arm: convergence of pid (default)'
set xlabel 'evaluation'
set ylabel 'cost (1 = reference gains)'
plot 'history.csv' using 1:($5==1 ? $3 : 1/0) every ::1 with points pt 7 ps 0.3 lc rgb '#9999cc' title 'feasible evaluations', \
     'history.csv' using 1:6 every ::1 with lines lw 2 lc rgb '#cc3333' title 'best feasible so far'
set output
