reef_gtest(test_core SOURCES test_registry.cpp test_integrator.cpp test_sim.cpp LIBS reef_core
  PHYSICS Integrator.* Sim.EnergyConserved* Sim.FrictionHistory*)
reef_check_labels()
