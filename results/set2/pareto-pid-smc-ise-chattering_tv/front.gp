# Written by armtune; rerun with: gnuplot front.gp
set terminal pngcairo size 1200,900 noenhanced font 'Sans,10'
set output 'front.png.tmp'
set datafile separator ','
set grid
set key top right
set title 'Parameter set 2 (paper, Table I): pid-smc Pareto front (inside the hypervolume reference box)'
set xlabel 'ise'
set ylabel 'chattering_tv'
set xrange [0:4.03338]
set yrange [0:321.171]
plot 'population.csv' using (column(22)==1 ? $9 : 1/0):10 every ::1 with points pt 7 ps 0.5 lc rgb '#bbbbbb' title 'final population', \
     'front-nsga2.csv' using 9:10 every ::1 with points pt 7 ps 0.6 lc rgb '#7fa7df' title 'front of nsga2', \
     'front-eps.csv' using 9:10 every ::1 with points pt 2 ps 1.5 lw 2 lc rgb '#cc3333' title 'epsilon-constraint points', \
     'front.csv' using 9:10 every ::1 with lines lw 2 lc rgb '#1f5fbf' title 'the front (union of both)', \
     '-' using 1:2 with points pt 3 ps 3 lw 2 lc rgb 'black' title 'paper gains', \
     '-' using 1:2 with points pt 6 ps 3 lw 2 lc rgb '#22aa22' title 'knee'
1.920656212,152.9386867
e
0.7901154439,70.37232337
e
set output
