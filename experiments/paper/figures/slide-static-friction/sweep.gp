set terminal pngcairo size 900,600 font 'Sans,10'
set termoption noenhanced
set output 'sweep.png'
f(x) = 0 + (-0.3535151404) + (62.64041625)*x**1 + (-16.79332976)*x**2
g(x) = 0 + (0.3624) + (51.867)*x**1 + (-2.2825)*x**2
set title "slide: sliding_angle_deg against contact.stem-steel.static_friction (5 replicates per value)"
set xlabel "contact.stem-steel.static_friction"
set ylabel "sliding_angle_deg"
set grid
set key left top
set samples 400
set xrange [0.06:0.94]
set arrow 1 from first 0.5758674069, graph 0 to first 0.5758674069, graph 1 nohead dt 3 lc rgb 'dark-green'
set label 1 "fit inverts to 0.5759" at first 0.5758674069, graph 0.05 offset 1,0 tc rgb 'dark-green'
plot "sweep.dat" using 1:2:3 with yerrorbars pt 7 lc rgb 'black' title "simulated mean +- std", \
     f(x) lw 2 lc rgb 'blue' title "fit: y = -16.7933x^2 + 62.6404x - 0.353515, R^2 = 1.0000", \
     g(x) lw 2 dt 2 lc rgb 'orange-red' title "reference: y = -2.2825x^2 + 51.867x + 0.3624", \
     30.15 dt 4 lw 1 lc rgb 'red' title "target 30.15"

unset output
