set terminal pngcairo size 900,600 font 'Sans,10'
set termoption noenhanced
set output 'sweep.png'
f(x) = 0 + (299.0346905) + (-3584.279927)*x**1 + (12305.44997)*x**2
g(x) = 0 + (-8.5972) + (2066.5)*x**1 + (1494.6)*x**2
set title "roll: rolling_distance_mm against contact.stem-steel.rolling_friction (5 replicates per value)"
set xlabel "contact.stem-steel.rolling_friction"
set ylabel "rolling_distance_mm"
set grid
set key left top
set samples 400
set xrange [0.045:0.155]
plot "sweep.dat" using 1:2:3 with yerrorbars pt 7 lc rgb 'black' title "simulated mean +- std", \
     f(x) lw 2 lc rgb 'blue' title "fit: y = 12305.4x^2 - 3584.28x + 299.035, R^2 = 0.9923", \
     g(x) lw 2 dt 2 lc rgb 'orange-red' title "reference: y = 1494.6x^2 + 2066.5x - 8.5972", \
     161.32 dt 4 lw 1 lc rgb 'red' title "target 161.3"

unset output
