# Written by armtune; rerun with: gnuplot hypervolume.gp
set terminal pngcairo size 900,500 noenhanced font 'Sans,10'
set output 'hypervolume.png.tmp'
set datafile separator ','
set grid
set xlabel 'generation'
set ylabel 'hypervolume'
set title 'Parameter set 2 (paper, Table I): pid-smc Pareto front (inside the hypervolume reference box): hypervolume per generation'
plot 'hypervolume.csv' using 1:2 every ::1 with lines lw 2 notitle
set output
