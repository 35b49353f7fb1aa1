// libFuzzer target: the simulator's URDF reader (urdfdom + our model
// builder).  Any text must give a model with finite, positive masses or a
// one-line error; never a crash or undefined behaviour.
#include <cmath>
#include <cstdint>
#include <string>

#include "sim_model.hpp"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
    std::string text(reinterpret_cast<const char *>(data), size);
    hyqsim::RobotModel m;
    std::string err;
    if (hyqsim::parse_robot_model(text, "fuzz.urdf", m, err)) {
        if (!(m.total_mass > 0.0) || !std::isfinite(m.total_mass))
            __builtin_trap();
    } else if (err.empty() || err.find('\n') != std::string::npos) {
        __builtin_trap();
    }
    return 0;
}
