# Written by armtune; rerun with: gnuplot response.gp
set terminal pngcairo size 1400,900 noenhanced font 'Sans,10'
set output 'response.png.tmp'
set datafile separator ','
set key top right
set grid
set multiplot layout 2,2 title 'Parameter set 1, tuned without settling later than the paper: paper vs tuned pid-smc'
set title '(a) error of theta1'
set xlabel 't [s]'
set ylabel 'e1 [rad]'
plot 'trajectory-paper.csv' using 1:10 every ::1 with lines lw 1.5 title 'pid-smc (paper gains)', 'trajectory-tuned.csv' using 1:10 every ::1 with lines lw 1.5 title 'pid-smc (tuned)'
set title '(b) error of theta2'
set xlabel 't [s]'
set ylabel 'e2 [rad]'
plot 'trajectory-paper.csv' using 1:11 every ::1 with lines lw 1.5 title 'pid-smc (paper gains)', 'trajectory-tuned.csv' using 1:11 every ::1 with lines lw 1.5 title 'pid-smc (tuned)'
set title '(c) torque of joint 1'
set xlabel 't [s]'
set ylabel 'tau1 [N m]'
plot 'trajectory-paper.csv' using 1:8 every ::1 with lines lw 1.5 title 'pid-smc (paper gains)', 'trajectory-tuned.csv' using 1:8 every ::1 with lines lw 1.5 title 'pid-smc (tuned)'
set title '(d) torque of joint 2'
set xlabel 't [s]'
set ylabel 'tau2 [N m]'
plot 'trajectory-paper.csv' using 1:9 every ::1 with lines lw 1.5 title 'pid-smc (paper gains)', 'trajectory-tuned.csv' using 1:9 every ::1 with lines lw 1.5 title 'pid-smc (tuned)'
unset multiplot
set output
