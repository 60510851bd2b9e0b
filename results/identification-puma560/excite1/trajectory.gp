# Written by armtune; rerun with: gnuplot trajectory.gp
set terminal pngcairo size 1100,700 noenhanced font 'Sans,10'
set output 'trajectory.png.tmp'
set datafile separator ','
set key outside right
set grid
set multiplot layout 3,1 title 'PUMA 560 with its drives: joint PID, anti-windup, torque limits: exciting trajectory'
set ylabel 'q [rad]'
plot 'trajectory.csv' using 1:2 every ::1 with lines lw 1.5 title 'joint1', 'trajectory.csv' using 1:3 every ::1 with lines lw 1.5 title 'joint2', 'trajectory.csv' using 1:4 every ::1 with lines lw 1.5 title 'joint3', 'trajectory.csv' using 1:5 every ::1 with lines lw 1.5 title 'joint4', 'trajectory.csv' using 1:6 every ::1 with lines lw 1.5 title 'joint5', 'trajectory.csv' using 1:7 every ::1 with lines lw 1.5 title 'joint6'
set ylabel 'dq [rad/s]'
plot 'trajectory.csv' using 1:8 every ::1 with lines lw 1.5 title 'joint1', 'trajectory.csv' using 1:9 every ::1 with lines lw 1.5 title 'joint2', 'trajectory.csv' using 1:10 every ::1 with lines lw 1.5 title 'joint3', 'trajectory.csv' using 1:11 every ::1 with lines lw 1.5 title 'joint4', 'trajectory.csv' using 1:12 every ::1 with lines lw 1.5 title 'joint5', 'trajectory.csv' using 1:13 every ::1 with lines lw 1.5 title 'joint6'
set ylabel 'ddq [rad/s^2]'
set xlabel 't [s]'
plot 'trajectory.csv' using 1:14 every ::1 with lines lw 1.5 title 'joint1', 'trajectory.csv' using 1:15 every ::1 with lines lw 1.5 title 'joint2', 'trajectory.csv' using 1:16 every ::1 with lines lw 1.5 title 'joint3', 'trajectory.csv' using 1:17 every ::1 with lines lw 1.5 title 'joint4', 'trajectory.csv' using 1:18 every ::1 with lines lw 1.5 title 'joint5', 'trajectory.csv' using 1:19 every ::1 with lines lw 1.5 title 'joint6'
unset multiplot
set output
