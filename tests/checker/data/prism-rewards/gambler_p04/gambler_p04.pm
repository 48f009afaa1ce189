// Gambler's ruin: start with k=5, bet 1 per round, stop at 0 or N=10.
// p is the probability of winning a round (exported with -const p=0.5 or -const p=0.4).
dtmc

const int N = 10;
const double p;

module gambler
  k : [0..N] init 5;

  [] k>0 & k<N -> p : (k'=k+1) + (1-p) : (k'=k-1);
  [] k=0 | k=N -> true;
endmodule

label "end" = k=0 | k=N;
label "win" = k=N;

// one round per step while playing (expected duration of the game)
rewards "steps"
  k>0 & k<N : 1;
endrewards

// state reward = current wealth (0 in k=0: zero entries), plus a fee of 0.5 per round played
rewards "wealth"
  true : k;
  [] k>0 & k<N : 0.5;
endrewards
