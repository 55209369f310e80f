set terminal pngcairo size 900,600 font 'Sans,10'
set termoption noenhanced
set output 'sweep.png'
f(x) = 0 + (541.8044632) + (-11587.16946)*x**1 + (77638.68561)*x**2
set title "roll: rolling_distance_mm against contact.stem-steel.rolling_friction (5 replicates per value)"
set xlabel "contact.stem-steel.rolling_friction"
set ylabel "rolling_distance_mm"
set grid
set key left top
set samples 400
set xrange [0.039:0.061]
set arrow 1 from first 0.04878067, graph 0 to first 0.04878067, graph 1 nohead dt 3 lc rgb 'dark-green'
set label 1 "fit inverts to 0.04878" at first 0.04878067, graph 0.05 offset 1,0 tc rgb 'dark-green'
plot "sweep.dat" using 1:2:3 with yerrorbars pt 7 lc rgb 'black' title "simulated mean +- std", \
     f(x) lw 2 lc rgb 'blue' title "fit: y = 77638.7x^2 - 11587.2x + 541.804, R^2 = 0.9999", \
     161.32 dt 4 lw 1 lc rgb 'red' title "target 161.3"

unset output
