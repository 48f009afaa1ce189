// Birth-death chain (discrete-time queue) with 6 states:
// up with probability 0.3, down with 0.5, stay otherwise.
// Stationary distribution: pi(s) proportional to 0.6^s.
dtmc

module bd
  s : [0..5] init 0;

  [] s=0 -> 0.3 : (s'=1) + 0.7 : true;
  [] s>0 & s<5 -> 0.3 : (s'=s+1) + 0.5 : (s'=s-1) + 0.2 : true;
  [] s=5 -> 0.5 : (s'=4) + 0.5 : true;
endmodule

label "high" = s>=4;
label "empty" = s=0;

// holding cost: queue length per step (state reward only)
rewards "cost"
  true : s;
endrewards

// 2 per step while busy (state reward) and 10 per step taken in the full state (transition reward)
rewards "busy"
  s>0 : 2;
  [] s=5 : 10;
endrewards
