// Two BSCCs behind transient states; the steady state depends on the initial state.
// 0 -> 1 (0.3) -> A = {3,4};  0 -> 2 (0.7), 2 loops (0.5) then -> B = {5,6,7}.
dtmc

module m
  s : [0..7] init 0;

  [] s=0 -> 0.3 : (s'=1) + 0.7 : (s'=2);
  [] s=1 -> (s'=3);
  [] s=2 -> 0.5 : true + 0.5 : (s'=5);
  // BSCC A: stationary (1/3, 2/3)
  [] s=3 -> (s'=4);
  [] s=4 -> 0.5 : (s'=3) + 0.5 : true;
  // BSCC B: stationary (2/5, 2/5, 1/5)
  [] s=5 -> (s'=6);
  [] s=6 -> 0.5 : (s'=5) + 0.5 : (s'=7);
  [] s=7 -> (s'=5);
endmodule

label "t" = s<=2;
label "a" = s=3 | s=4;
label "b" = s>=5;
label "x" = s=4;
label "y" = s=7;

// state rewards in every state but 1 and 2; transition rewards from 2 and 4
rewards "r"
  s=0 : 0.25;
  s=3 : 1;
  s=4 : 2;
  s=5 : 3;
  s=6 : 4;
  s=7 : 5;
  [] s=2 : 1;
  [] s=4 : 0.5;
endrewards

// 1 per time step
rewards "time"
  true : 1;
endrewards
