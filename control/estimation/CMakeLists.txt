# control/estimation/: state estimators (velocity, blood flow) implementing control/state_estimator.hpp.
