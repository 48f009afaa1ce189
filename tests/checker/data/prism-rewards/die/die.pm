// Knuth-Yao die: a fair six-sided die simulated by fair coin flips.
dtmc

module die
  // local state: 0 start, 1..6 intermediate, 7 done
  s : [0..7] init 0;
  // value of the die
  d : [0..6] init 0;

  [] s=0 -> 0.5 : (s'=1) + 0.5 : (s'=2);
  [] s=1 -> 0.5 : (s'=3) + 0.5 : (s'=4);
  [] s=2 -> 0.5 : (s'=5) + 0.5 : (s'=6);
  [] s=3 -> 0.5 : (s'=1) + 0.5 : (s'=7) & (d'=1);
  [] s=4 -> 0.5 : (s'=7) & (d'=2) + 0.5 : (s'=7) & (d'=3);
  [] s=5 -> 0.5 : (s'=7) & (d'=4) + 0.5 : (s'=7) & (d'=5);
  [] s=6 -> 0.5 : (s'=2) + 0.5 : (s'=7) & (d'=6);
  [] s=7 -> (s'=7);
endmodule

label "done" = s=7;
label "six" = s=7 & d=6;

// one coin flip per step taken in a non-final state (state reward)
rewards "coin_flips"
  s<7 : 1;
endrewards

// the same count, as a reward on every transition leaving a state with s<7
rewards "steps"
  [] s<7 : 1;
endrewards
