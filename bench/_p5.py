import cProfile, pstats, pputils
Q0=(-1.,-1.,0.)
for _ in range(3): pputils.simulate("3.16", Q0)
pr = cProfile.Profile(); pr.enable()
for _ in range(20): pputils.simulate("3.16", Q0)
pr.disable(); st = pstats.Stats(pr); st.sort_stats("cumulative").print_stats(40)
