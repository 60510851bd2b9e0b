# Written by armtune; rerun with: gnuplot response.gp
set terminal pngcairo size 1400,1020 noenhanced font 'Sans,10'
set output "response.png.tmp"
set datafile separator ','
set key top right
set grid
set multiplot layout 3,2 title "Planar three-link arm (URDF): paper vs tuned pid-smc"
set title "error of joint 1"
set xlabel 't [s]'
set ylabel "e1 [rad]"
plot "trajectory-paper.csv" using 1:14 every ::1 with lines lw 1.5 title "pid-smc (paper gains)", "trajectory-tuned.csv" using 1:14 every ::1 with lines lw 1.5 title "pid-smc (tuned)"
set title "torque of joint 1"
set xlabel 't [s]'
set ylabel "tau1 [N m]"
plot "trajectory-paper.csv" using 1:11 every ::1 with lines lw 1.5 title "pid-smc (paper gains)", "trajectory-tuned.csv" using 1:11 every ::1 with lines lw 1.5 title "pid-smc (tuned)"
set title "error of joint 2"
set xlabel 't [s]'
set ylabel "e2 [rad]"
plot "trajectory-paper.csv" using 1:15 every ::1 with lines lw 1.5 title "pid-smc (paper gains)", "trajectory-tuned.csv" using 1:15 every ::1 with lines lw 1.5 title "pid-smc (tuned)"
set title "torque of joint 2"
set xlabel 't [s]'
set ylabel "tau2 [N m]"
plot "trajectory-paper.csv" using 1:12 every ::1 with lines lw 1.5 title "pid-smc (paper gains)", "trajectory-tuned.csv" using 1:12 every ::1 with lines lw 1.5 title "pid-smc (tuned)"
set title "error of joint 3"
set xlabel 't [s]'
set ylabel "e3 [rad]"
plot "trajectory-paper.csv" using 1:16 every ::1 with lines lw 1.5 title "pid-smc (paper gains)", "trajectory-tuned.csv" using 1:16 every ::1 with lines lw 1.5 title "pid-smc (tuned)"
set title "torque of joint 3"
set xlabel 't [s]'
set ylabel "tau3 [N m]"
plot "trajectory-paper.csv" using 1:13 every ::1 with lines lw 1.5 title "pid-smc (paper gains)", "trajectory-tuned.csv" using 1:13 every ::1 with lines lw 1.5 title "pid-smc (tuned)"
unset multiplot
set output
