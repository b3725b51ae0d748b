// OMPL's planners on an abstract problem file (docs/planning-problems.md), the file that
// `mammoth plan --problem` reads: the same n-dimensional box, the same box obstacles, the same
// motion-checking resolution and the path-length objective, built in OMPL with a compiled
// validity checker. Runs go through OMPL's own Benchmark class, which writes the log
// (`--log`, OMPL's benchmark format); each run is also printed as one JSON line for
// benches/peers/ompl_peer.py.
//
// Build: benches/peers/build_ompl_peer.sh (installs libompl-dev where it is missing).
// Usage: ompl_peer PROBLEM.json --planner fmt|bfmt|rrtstar|informed-rrtstar|bitstar
//            [--samples N] [--time-limit S] [--trials R] [--seed K] [--log FILE]
// Settings, to match the twin's planners (crates/mammoth-planner):
//   FMT*, BFMT*: N samples, k-nearest with OMPL's k = (2 r)^d (e/d) log n at radius multiplier
//     r = 1 (the twin's k_fmt), no extended FMT (one batch, as the twin's), collision cache
//     and no heuristics (OMPL's defaults); BFMT* swaps trees every time and ends on
//     optimality (the twin's Termination::Best).
//   RRT*, Informed RRT*, BIT*: run to the time limit; OMPL's default range (a fifth of the
//     space's diagonal) and goal bias 0.05, BIT*'s 100 samples a batch, as the twin's.

#include <ompl/base/ProblemDefinition.h>
#include <ompl/base/SpaceInformation.h>
#include <ompl/base/StateValidityChecker.h>
#include <ompl/base/objectives/PathLengthOptimizationObjective.h>
#include <ompl/base/spaces/RealVectorStateSpace.h>
#include <ompl/geometric/SimpleSetup.h>
#include <ompl/geometric/planners/fmt/BFMT.h>
#include <ompl/geometric/planners/fmt/FMT.h>
#include <ompl/geometric/planners/informedtrees/BITstar.h>
#include <ompl/geometric/planners/rrt/InformedRRTstar.h>
#include <ompl/geometric/planners/rrt/RRTstar.h>
#include <ompl/tools/benchmark/Benchmark.h>
#include <ompl/util/Console.h>
#include <ompl/util/RandomNumbers.h>
#include <ompl/util/Time.h>

#include <nlohmann/json.hpp>

#include <cmath>
#include <cstdio>
#include <fstream>
#include <iostream>
#include <limits>
#include <memory>
#include <sstream>
#include <string>
#include <vector>

namespace ob = ompl::base;
namespace og = ompl::geometric;
using json = nlohmann::json;

namespace {

// Exit status for bad input, as the twin's CLI.
constexpr int BAD_INPUT = 2;

[[noreturn]] void fail(const std::string &what) {
    std::cerr << "ompl_peer: " << what << std::endl;
    std::exit(BAD_INPUT);
}

struct Problem {
    std::string name;
    std::size_t dim = 0;
    std::vector<double> lower, upper, start, goal;
    double resolution = 0.0;
    // Obstacle j's corners at [j * dim, (j + 1) * dim).
    std::vector<double> obstacle_min, obstacle_max;
};

// Field `key` of `j`, n numbers (any number when n is 0); `label` names it in errors.
std::vector<double> vector_field(const json &j, const std::string &key, const std::string &label, std::size_t n) {
    const std::string field = label.empty() ? key : label;
    if (!j.is_object() || !j.contains(key) || !j[key].is_array()) fail(field + ": missing or not an array");
    std::vector<double> v;
    for (const auto &x : j[key]) {
        if (!x.is_number()) fail(field + ": not a number");
        v.push_back(x.get<double>());
    }
    if (n != 0 && v.size() != n) fail(field + ": " + std::to_string(v.size()) + " values, want " + std::to_string(n));
    return v;
}

// The file, with the checks the twin's reader makes on the fields this program uses (the twin
// checks the rest: run `mammoth plan --problem FILE` for its full diagnosis).
Problem load(const std::string &path) {
    std::ifstream in(path);
    if (!in) fail("cannot read " + path);
    json j;
    try {
        in >> j;
    } catch (const json::parse_error &e) {
        fail(path + ": " + e.what());
    }
    Problem p;
    if (j.value("format", "") != "mammoth-box-problem/1") fail(path + ": format is not mammoth-box-problem/1");
    p.name = j.value("name", "problem");
    p.lower = vector_field(j, "lower", "", 0);
    p.dim = p.lower.size();
    if (p.dim < 2 || p.dim > 16) fail(path + ": lower: 2 to 16 dimensions");
    p.upper = vector_field(j, "upper", "", p.dim);
    p.start = vector_field(j, "start", "", p.dim);
    p.goal = vector_field(j, "goal", "", p.dim);
    for (std::size_t i = 0; i < p.dim; ++i)
        if (!(p.lower[i] < p.upper[i])) fail(path + ": upper[" + std::to_string(i) + "] is not above lower");
    if (!j.contains("resolution") || !j["resolution"].is_number()) fail(path + ": resolution: missing");
    p.resolution = j["resolution"].get<double>();
    if (!(p.resolution > 0.0)) fail(path + ": resolution: must be > 0");
    if (!j.contains("obstacles") || !j["obstacles"].is_array()) fail(path + ": obstacles: missing");
    std::size_t k = 0;
    for (const auto &o : j["obstacles"]) {
        const std::string at = "obstacles[" + std::to_string(k++) + "]";
        auto lo = vector_field(o, "min", path + ": " + at + ".min", p.dim);
        auto hi = vector_field(o, "max", path + ": " + at + ".max", p.dim);
        p.obstacle_min.insert(p.obstacle_min.end(), lo.begin(), lo.end());
        p.obstacle_max.insert(p.obstacle_max.end(), hi.begin(), hi.end());
    }
    return p;
}

// Within the bounds and outside every (closed) box: the twin's BoxProblem::free, one pass
// over the flat corner arrays.
class BoxValidity : public ob::StateValidityChecker {
public:
    BoxValidity(const ob::SpaceInformationPtr &si, const Problem &p) : ob::StateValidityChecker(si), p_(p) {}

    bool isValid(const ob::State *state) const override {
        const double *x = state->as<ob::RealVectorStateSpace::StateType>()->values;
        const std::size_t n = p_.dim;
        for (std::size_t i = 0; i < n; ++i)
            if (!(p_.lower[i] <= x[i] && x[i] <= p_.upper[i])) return false;
        const std::size_t count = p_.obstacle_min.size() / n;
        for (std::size_t j = 0; j < count; ++j) {
            const double *lo = &p_.obstacle_min[j * n];
            const double *hi = &p_.obstacle_max[j * n];
            bool inside = true;
            for (std::size_t i = 0; i < n; ++i)
                if (!(lo[i] <= x[i] && x[i] <= hi[i])) {
                    inside = false;
                    break;
                }
            if (inside) return false;
        }
        return true;
    }

private:
    const Problem &p_;
};

struct Args {
    std::string problem, planner = "fmt", log;
    unsigned samples = 1000;
    double time_limit = 10.0;
    unsigned trials = 10;
    unsigned long seed = 1;
};

Args parse(int argc, char **argv) {
    Args a;
    if (argc < 2) fail("usage: ompl_peer PROBLEM.json --planner NAME [--samples N] [--time-limit S] [--trials R] [--seed K] [--log FILE]");
    a.problem = argv[1];
    auto number = [](const std::string &flag, const char *text) {
        char *end = nullptr;
        double v = std::strtod(text, &end);
        if (end == text || *end != '\0' || !std::isfinite(v) || v <= 0) fail(flag + ": '" + text + "' is not a positive number");
        return v;
    };
    for (int i = 2; i < argc; i += 2) {
        std::string flag = argv[i];
        if (i + 1 >= argc) fail(flag + ": missing value");
        const char *v = argv[i + 1];
        if (flag == "--planner") a.planner = v;
        else if (flag == "--samples") a.samples = (unsigned)number(flag, v);
        else if (flag == "--time-limit") a.time_limit = number(flag, v);
        else if (flag == "--trials") a.trials = (unsigned)number(flag, v);
        else if (flag == "--seed") a.seed = (unsigned long)number(flag, v);
        else if (flag == "--log") a.log = v;
        else fail("unknown flag " + flag);
    }
    return a;
}

ob::PlannerPtr make_planner(const Args &a, const ob::SpaceInformationPtr &si, bool &batch) {
    batch = a.planner == "fmt" || a.planner == "bfmt";
    const std::string n = "_n" + std::to_string(a.samples);
    // The settings FMT* and BFMT* share (see the head of this file).
    auto batch_settings = [&](auto &p) {
        p->setNumSamples(a.samples);
        p->setNearestK(true);
        p->setRadiusMultiplier(1.0);
        p->setExtendedFMT(false);
        p->setCacheCC(true);
        p->setHeuristics(false);
    };
    if (a.planner == "fmt") {
        auto p = std::make_shared<og::FMT>(si);
        batch_settings(p);
        p->setName("OMPL_FMT*" + n);
        return p;
    }
    if (a.planner == "bfmt") {
        auto p = std::make_shared<og::BFMT>(si);
        batch_settings(p);
        p->setExploration(false);  // swap trees every time
        p->setTermination(true);   // optimality
        p->setName("OMPL_BFMT*" + n);
        return p;
    }
    if (a.planner == "rrtstar") {
        auto p = std::make_shared<og::RRTstar>(si);
        p->setGoalBias(0.05);
        p->setName("OMPL_RRT*");
        return p;
    }
    if (a.planner == "informed-rrtstar") {
        auto p = std::make_shared<og::InformedRRTstar>(si);
        p->setGoalBias(0.05);
        p->setName("OMPL_Informed_RRT*");
        return p;
    }
    if (a.planner == "bitstar") {
        auto p = std::make_shared<og::BITstar>(si);
        p->setSamplesPerBatch(100);
        p->setName("OMPL_BIT*");
        return p;
    }
    fail("--planner: '" + a.planner + "' is not fmt, bfmt, rrtstar, informed-rrtstar or bitstar");
}

}  // namespace

int main(int argc, char **argv) {
    const Args a = parse(argc, argv);
    // Before any of OMPL's generators exists, or it is ignored.
    ompl::RNG::setSeed(a.seed);
    ompl::msg::setLogLevel(ompl::msg::LOG_WARN);
    const Problem p = load(a.problem);

    auto space = std::make_shared<ob::RealVectorStateSpace>(p.dim);
    ob::RealVectorBounds bounds(p.dim);
    for (std::size_t i = 0; i < p.dim; ++i) {
        bounds.setLow(i, p.lower[i]);
        bounds.setHigh(i, p.upper[i]);
    }
    space->setBounds(bounds);
    og::SimpleSetup ss(space);
    auto si = ss.getSpaceInformation();
    ss.setStateValidityChecker(std::make_shared<BoxValidity>(si, p));
    // A motion is checked at ceil(length / resolution) - 1 interior states, as the twin's:
    // OMPL's resolution is a fraction of the space's maximum extent.
    si->setStateValidityCheckingResolution(p.resolution / space->getMaximumExtent());
    ob::ScopedState<> start(space), goal(space);
    for (std::size_t i = 0; i < p.dim; ++i) {
        start[i] = p.start[i];
        goal[i] = p.goal[i];
    }
    ss.setStartAndGoalStates(start, goal);
    auto objective = std::make_shared<ob::PathLengthOptimizationObjective>(si);
    ss.setOptimizationObjective(objective);

    bool batch = false;
    auto planner = make_planner(a, si, batch);
    ompl::tools::Benchmark b(ss, p.name);
    b.addExperimentParameter("problem", "VARCHAR(512)", a.problem);
    b.addPlanner(planner);

    // The time of each run's first solution: OMPL reports every improvement through the
    // problem's intermediate-solution callback, which the batch planners do not call (their
    // one solution comes at the end).
    ompl::time::point started;
    double first = std::numeric_limits<double>::quiet_NaN();
    b.setPreRunEvent([&](const ob::PlannerPtr &) {
        first = std::numeric_limits<double>::quiet_NaN();
        ss.getProblemDefinition()->setIntermediateSolutionCallback(
            [&](const ob::Planner *, const std::vector<const ob::State *> &, const ob::Cost) {
                if (std::isnan(first)) first = ompl::time::seconds(ompl::time::now() - started);
            });
        started = ompl::time::now();
    });
    b.setPostRunEvent([&](const ob::PlannerPtr &, ompl::tools::Benchmark::RunProperties &run) {
        run["first solution time REAL"] = std::isnan(first) ? run["time REAL"] : ompl::toString(first);
    });

    ompl::tools::Benchmark::Request request(batch ? 1e6 : a.time_limit, 1e6, a.trials, 0.05, false, false, false);
    b.benchmark(request);
    if (!a.log.empty() && !b.saveResultsToFile(a.log.c_str())) fail("cannot write " + a.log);

    const auto &runs = b.getRecordedExperimentData().planners.at(0).runs;
    for (const auto &run : runs) {
        auto get = [&](const std::string &key) {
            auto it = run.find(key);
            return it == run.end() ? std::string() : it->second;
        };
        const bool solved = get("solved BOOLEAN") == "1";
        json line = {
            {"planner", a.planner},
            {"samples", batch ? json(a.samples) : json(nullptr)},
            {"success", solved},
            {"cost", solved ? json(std::stod(get("solution length REAL"))) : json(nullptr)},
            {"time_s", std::stod(get("time REAL"))},
            {"first_solution_s", solved ? json(std::stod(get("first solution time REAL"))) : json(nullptr)},
            {"graph_states", std::stol(get("graph states INTEGER"))},
        };
        std::cout << line.dump() << "\n";
    }
    return 0;
}
