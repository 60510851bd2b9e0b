# Written by armtune; rerun with: gnuplot response.gp
set terminal pngcairo size 1400,1920 noenhanced font 'Sans,10'
set output "response.png.tmp"
set datafile separator ','
set key top right
set grid
set multiplot layout 6,2 title "PUMA 560, six joints (URDF): paper vs tuned pid-smc"
set title "error of joint 1"
set xlabel 't [s]'
set ylabel "e1 [rad]"
plot "trajectory-paper.csv" using 1:26 every ::1 with lines lw 1.5 title "pid-smc (paper gains)", "trajectory-tuned.csv" using 1:26 every ::1 with lines lw 1.5 title "pid-smc (tuned)"
set title "torque of joint 1"
set xlabel 't [s]'
set ylabel "tau1 [N m]"
plot "trajectory-paper.csv" using 1:20 every ::1 with lines lw 1.5 title "pid-smc (paper gains)", "trajectory-tuned.csv" using 1:20 every ::1 with lines lw 1.5 title "pid-smc (tuned)"
set title "error of joint 2"
set xlabel 't [s]'
set ylabel "e2 [rad]"
plot "trajectory-paper.csv" using 1:27 every ::1 with lines lw 1.5 title "pid-smc (paper gains)", "trajectory-tuned.csv" using 1:27 every ::1 with lines lw 1.5 title "pid-smc (tuned)"
set title "torque of joint 2"
set xlabel 't [s]'
set ylabel "tau2 [N m]"
plot "trajectory-paper.csv" using 1:21 every ::1 with lines lw 1.5 title "pid-smc (paper gains)", "trajectory-tuned.csv" using 1:21 every ::1 with lines lw 1.5 title "pid-smc (tuned)"
set title "error of joint 3"
set xlabel 't [s]'
set ylabel "e3 [rad]"
plot "trajectory-paper.csv" using 1:28 every ::1 with lines lw 1.5 title "pid-smc (paper gains)", "trajectory-tuned.csv" using 1:28 every ::1 with lines lw 1.5 title "pid-smc (tuned)"
set title "torque of joint 3"
set xlabel 't [s]'
set ylabel "tau3 [N m]"
plot "trajectory-paper.csv" using 1:22 every ::1 with lines lw 1.5 title "pid-smc (paper gains)", "trajectory-tuned.csv" using 1:22 every ::1 with lines lw 1.5 title "pid-smc (tuned)"
set title "error of joint 4"
set xlabel 't [s]'
set ylabel "e4 [rad]"
plot "trajectory-paper.csv" using 1:29 every ::1 with lines lw 1.5 title "pid-smc (paper gains)", "trajectory-tuned.csv" using 1:29 every ::1 with lines lw 1.5 title "pid-smc (tuned)"
set title "torque of joint 4"
set xlabel 't [s]'
set ylabel "tau4 [N m]"
plot "trajectory-paper.csv" using 1:23 every ::1 with lines lw 1.5 title "pid-smc (paper gains)", "trajectory-tuned.csv" using 1:23 every ::1 with lines lw 1.5 title "pid-smc (tuned)"
set title "error of joint 5"
set xlabel 't [s]'
set ylabel "e5 [rad]"
plot "trajectory-paper.csv" using 1:30 every ::1 with lines lw 1.5 title "pid-smc (paper gains)", "trajectory-tuned.csv" using 1:30 every ::1 with lines lw 1.5 title "pid-smc (tuned)"
set title "torque of joint 5"
set xlabel 't [s]'
set ylabel "tau5 [N m]"
plot "trajectory-paper.csv" using 1:24 every ::1 with lines lw 1.5 title "pid-smc (paper gains)", "trajectory-tuned.csv" using 1:24 every ::1 with lines lw 1.5 title "pid-smc (tuned)"
set title "error of joint 6"
set xlabel 't [s]'
set ylabel "e6 [rad]"
plot "trajectory-paper.csv" using 1:31 every ::1 with lines lw 1.5 title "pid-smc (paper gains)", "trajectory-tuned.csv" using 1:31 every ::1 with lines lw 1.5 title "pid-smc (tuned)"
set title "torque of joint 6"
set xlabel 't [s]'
set ylabel "tau6 [N m]"
plot "trajectory-paper.csv" using 1:25 every ::1 with lines lw 1.5 title "pid-smc (paper gains)", "trajectory-tuned.csv" using 1:25 every ::1 with lines lw 1.5 title "pid-smc (tuned)"
unset multiplot
set output
