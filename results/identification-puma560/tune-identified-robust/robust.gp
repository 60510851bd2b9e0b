# Written by armtune; rerun with: gnuplot robust.gp
set terminal pngcairo size 1400,900 noenhanced font 'Sans,10'
set output 'robust.png.tmp'
set datafile separator ','
set style fill solid 0.35 border -1
set style boxplot outliers pointtype 7
set style data boxplot
set boxwidth 0.5
set grid ytics
unset key
set xtics rotate by -20
set xtics ('reference, training' 1, 'tuned, training' 2, 'reference, validation' 3, 'tuned, validation' 4)
set xrange [0.3:4.7]
set multiplot layout 2,2 title 'PUMA 560 with its drives: joint PID, anti-windup, torque limits (identified): pid, training plants and unseen validation plants'
set title 'ise [rad^2 s]'
plot 'robust.csv' using (1):(column(1)==0 ? column(2) : 1/0) every ::1, 'robust.csv' using (2):(column(1)==1 ? column(2) : 1/0) every ::1, 'robust.csv' using (3):(column(1)==2 ? column(2) : 1/0) every ::1, 'robust.csv' using (4):(column(1)==3 ? column(2) : 1/0) every ::1
set title 'settling_time [s]'
plot 'robust.csv' using (1):(column(1)==0 ? column(3) : 1/0) every ::1, 'robust.csv' using (2):(column(1)==1 ? column(3) : 1/0) every ::1, 'robust.csv' using (3):(column(1)==2 ? column(3) : 1/0) every ::1, 'robust.csv' using (4):(column(1)==3 ? column(3) : 1/0) every ::1
set title 'peak_torque [N m]'
plot 'robust.csv' using (1):(column(1)==0 ? column(4) : 1/0) every ::1, 'robust.csv' using (2):(column(1)==1 ? column(4) : 1/0) every ::1, 'robust.csv' using (3):(column(1)==2 ? column(4) : 1/0) every ::1, 'robust.csv' using (4):(column(1)==3 ? column(4) : 1/0) every ::1
set title 'chattering_tv [N m]'
plot 'robust.csv' using (1):(column(1)==0 ? column(5) : 1/0) every ::1, 'robust.csv' using (2):(column(1)==1 ? column(5) : 1/0) every ::1, 'robust.csv' using (3):(column(1)==2 ? column(5) : 1/0) every ::1, 'robust.csv' using (4):(column(1)==3 ? column(5) : 1/0) every ::1
unset multiplot
set output
