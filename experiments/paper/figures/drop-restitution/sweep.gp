set terminal pngcairo size 900,600 font 'Sans,10'
set termoption noenhanced
set output 'sweep.png'
f(x) = 0 + (1.105729955) + (-7.509158537)*x**1 + (203.5723878)*x**2
g(x) = 0 + (2.4286) + (-14.891)*x**1 + (218.47)*x**2
set title "drop: rebound_height_mm against contact.stem-steel.restitution (5 replicates per value)"
set xlabel "contact.stem-steel.restitution"
set ylabel "rebound_height_mm"
set grid
set key left top
set samples 400
set xrange [0.06:0.94]
set arrow 1 from first 0.3254996462, graph 0 to first 0.3254996462, graph 1 nohead dt 3 lc rgb 'dark-green'
set label 1 "fit inverts to 0.3255" at first 0.3254996462, graph 0.05 offset 1,0 tc rgb 'dark-green'
plot "sweep.dat" using 1:2:3 with yerrorbars pt 7 lc rgb 'black' title "simulated mean +- std", \
     f(x) lw 2 lc rgb 'blue' title "fit: y = 203.572x^2 - 7.50916x + 1.10573, R^2 = 1.0000", \
     g(x) lw 2 dt 2 lc rgb 'orange-red' title "reference: y = 218.47x^2 - 14.891x + 2.4286", \
     20.23 dt 4 lw 1 lc rgb 'red' title "target 20.23"

unset output
