// Implementation pending (grading work item): see figure.hpp for the contract.
#include "plot/figure.hpp"
