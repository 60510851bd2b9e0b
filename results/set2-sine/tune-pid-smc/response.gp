# Written by armtune; rerun with: gnuplot response.gp
set terminal pngcairo size 1400,1250 noenhanced font 'Sans,10'
set output "response.png.tmp"
set datafile separator ','
set key top right
set grid
set multiplot layout 3,2 title "Parameter set 2, sine tracking about the target (tracking): paper vs tuned pid-smc"
set title "(a) theta1 and its reference"
set xlabel 't [s]'
set ylabel "q1 [rad]"
plot "trajectory-paper.csv" using 1:12 every ::1 with lines lw 2 dt 2 lc rgb 'black' title 'reference q_d', "trajectory-paper.csv" using 1:4 every ::1 with lines lt 1 lw 1.5 title "pid-smc (paper gains)", "trajectory-tuned.csv" using 1:4 every ::1 with lines lt 2 lw 1.5 title "pid-smc (tuned)"
set title "(b) theta2 and its reference"
set xlabel 't [s]'
set ylabel "q2 [rad]"
plot "trajectory-paper.csv" using 1:13 every ::1 with lines lw 2 dt 2 lc rgb 'black' title 'reference q_d', "trajectory-paper.csv" using 1:5 every ::1 with lines lt 1 lw 1.5 title "pid-smc (paper gains)", "trajectory-tuned.csv" using 1:5 every ::1 with lines lt 2 lw 1.5 title "pid-smc (tuned)"
set title "(c) tracking error e1 = qd1 - q1"
set xlabel 't [s]'
set ylabel "e1 [rad]"
plot "trajectory-paper.csv" using 1:10 every ::1 with lines lt 1 lw 1.5 title "pid-smc (paper gains)", "trajectory-tuned.csv" using 1:10 every ::1 with lines lt 2 lw 1.5 title "pid-smc (tuned)"
set title "(d) tracking error e2 = qd2 - q2"
set xlabel 't [s]'
set ylabel "e2 [rad]"
plot "trajectory-paper.csv" using 1:11 every ::1 with lines lt 1 lw 1.5 title "pid-smc (paper gains)", "trajectory-tuned.csv" using 1:11 every ::1 with lines lt 2 lw 1.5 title "pid-smc (tuned)"
set title "(e) torque of joint 1"
set xlabel 't [s]'
set ylabel "tau1 [N m]"
plot "trajectory-paper.csv" using 1:8 every ::1 with lines lt 1 lw 1.5 title "pid-smc (paper gains)", "trajectory-tuned.csv" using 1:8 every ::1 with lines lt 2 lw 1.5 title "pid-smc (tuned)"
set title "(f) torque of joint 2"
set xlabel 't [s]'
set ylabel "tau2 [N m]"
plot "trajectory-paper.csv" using 1:9 every ::1 with lines lt 1 lw 1.5 title "pid-smc (paper gains)", "trajectory-tuned.csv" using 1:9 every ::1 with lines lt 2 lw 1.5 title "pid-smc (tuned)"
unset multiplot
set output
