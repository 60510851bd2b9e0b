# Written by armtune; rerun with: gnuplot torque.gp
set terminal pngcairo size 1200,1640 noenhanced font 'Sans,10'
set output 'torque.png.tmp'
set datafile separator ','
set key top right
set grid
set multiplot layout 6,1 title 'PUMA 560 with its drives: joint PID, anti-windup, torque limits: measured and predicted torque on results/identification-puma560/run2.csv'
set ylabel 'joint1 [N m]'
plot 'torque.csv' every ::1 using 1:2 with lines lc rgb '#aaaaaa' title 'measured', '' every ::1 using 1:3 with lines lw 2 lc rgb '#1f77b4' title 'identified', '' every ::1 using 1:4 with lines dt 2 lw 2 lc rgb '#d62728' title 'problem model'
set ylabel 'joint2 [N m]'
plot 'torque.csv' every ::1 using 1:5 with lines lc rgb '#aaaaaa' title 'measured', '' every ::1 using 1:6 with lines lw 2 lc rgb '#1f77b4' title 'identified', '' every ::1 using 1:7 with lines dt 2 lw 2 lc rgb '#d62728' title 'problem model'
set ylabel 'joint3 [N m]'
plot 'torque.csv' every ::1 using 1:8 with lines lc rgb '#aaaaaa' title 'measured', '' every ::1 using 1:9 with lines lw 2 lc rgb '#1f77b4' title 'identified', '' every ::1 using 1:10 with lines dt 2 lw 2 lc rgb '#d62728' title 'problem model'
set ylabel 'joint4 [N m]'
plot 'torque.csv' every ::1 using 1:11 with lines lc rgb '#aaaaaa' title 'measured', '' every ::1 using 1:12 with lines lw 2 lc rgb '#1f77b4' title 'identified', '' every ::1 using 1:13 with lines dt 2 lw 2 lc rgb '#d62728' title 'problem model'
set ylabel 'joint5 [N m]'
plot 'torque.csv' every ::1 using 1:14 with lines lc rgb '#aaaaaa' title 'measured', '' every ::1 using 1:15 with lines lw 2 lc rgb '#1f77b4' title 'identified', '' every ::1 using 1:16 with lines dt 2 lw 2 lc rgb '#d62728' title 'problem model'
set ylabel 'joint6 [N m]'
set xlabel 't [s]'
plot 'torque.csv' every ::1 using 1:17 with lines lc rgb '#aaaaaa' title 'measured', '' every ::1 using 1:18 with lines lw 2 lc rgb '#1f77b4' title 'identified', '' every ::1 using 1:19 with lines dt 2 lw 2 lc rgb '#d62728' title 'problem model'
unset multiplot
set output
