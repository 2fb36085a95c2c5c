// ReefDEM umbrella header.
#pragma once

#include <reef/contact.hpp>
#include <reef/detector.hpp>
#include <reef/generator.hpp>
#include <reef/integrator.hpp>
#include <reef/shape.hpp>
#include <reef/sim.hpp>
#include <reef/sys.hpp>
#include <reef/wall.hpp>
#include <reef/summary.hpp>
