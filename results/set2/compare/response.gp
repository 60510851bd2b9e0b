# Written by armtune; rerun with: gnuplot response.gp
set terminal pngcairo size 1400,900 noenhanced font 'Sans,10'
set output 'response.png.tmp'
set datafile separator ','
set key top right
set grid
set multiplot layout 2,2 title 'Parameter set 2 (paper, Table I): nominal responses'
set title '(a) error of theta1'
set xlabel 't [s]'
set ylabel 'e1 [rad]'
plot 'trajectory-1.csv' using 1:10 every ::1 with lines lw 1.5 title 'pid (paper)', 'trajectory-2.csv' using 1:10 every ::1 with lines lw 1.5 title 'pid-smc (paper)', 'trajectory-3.csv' using 1:10 every ::1 with lines lw 1.5 title 'pid (tuned)', 'trajectory-4.csv' using 1:10 every ::1 with lines lw 1.5 title 'pid-smc (tuned)', 'trajectory-5.csv' using 1:10 every ::1 with lines lw 1.5 title 'pid (robust)', 'trajectory-6.csv' using 1:10 every ::1 with lines lw 1.5 title 'pid-smc (robust)'
set title '(b) error of theta2'
set xlabel 't [s]'
set ylabel 'e2 [rad]'
plot 'trajectory-1.csv' using 1:11 every ::1 with lines lw 1.5 title 'pid (paper)', 'trajectory-2.csv' using 1:11 every ::1 with lines lw 1.5 title 'pid-smc (paper)', 'trajectory-3.csv' using 1:11 every ::1 with lines lw 1.5 title 'pid (tuned)', 'trajectory-4.csv' using 1:11 every ::1 with lines lw 1.5 title 'pid-smc (tuned)', 'trajectory-5.csv' using 1:11 every ::1 with lines lw 1.5 title 'pid (robust)', 'trajectory-6.csv' using 1:11 every ::1 with lines lw 1.5 title 'pid-smc (robust)'
set title '(c) torque of joint 1'
set xlabel 't [s]'
set ylabel 'tau1 [N m]'
plot 'trajectory-1.csv' using 1:8 every ::1 with lines lw 1.5 title 'pid (paper)', 'trajectory-2.csv' using 1:8 every ::1 with lines lw 1.5 title 'pid-smc (paper)', 'trajectory-3.csv' using 1:8 every ::1 with lines lw 1.5 title 'pid (tuned)', 'trajectory-4.csv' using 1:8 every ::1 with lines lw 1.5 title 'pid-smc (tuned)', 'trajectory-5.csv' using 1:8 every ::1 with lines lw 1.5 title 'pid (robust)', 'trajectory-6.csv' using 1:8 every ::1 with lines lw 1.5 title 'pid-smc (robust)'
set title '(d) torque of joint 2'
set xlabel 't [s]'
set ylabel 'tau2 [N m]'
plot 'trajectory-1.csv' using 1:9 every ::1 with lines lw 1.5 title 'pid (paper)', 'trajectory-2.csv' using 1:9 every ::1 with lines lw 1.5 title 'pid-smc (paper)', 'trajectory-3.csv' using 1:9 every ::1 with lines lw 1.5 title 'pid (tuned)', 'trajectory-4.csv' using 1:9 every ::1 with lines lw 1.5 title 'pid-smc (tuned)', 'trajectory-5.csv' using 1:9 every ::1 with lines lw 1.5 title 'pid (robust)', 'trajectory-6.csv' using 1:9 every ::1 with lines lw 1.5 title 'pid-smc (robust)'
unset multiplot
set output
