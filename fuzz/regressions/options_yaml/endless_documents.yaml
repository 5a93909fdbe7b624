# A plan/A:
  lambdstartup:
 , freedra: -1aZ_iu
s: ~
p›žcoctartu