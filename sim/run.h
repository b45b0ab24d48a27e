// One scenario run: builds the network, starts SUMO, places the actors from the scenario's timing,
// steps traffic, feeds the metrics, and returns everything the store keeps. `sim` is the only place
// that knows the order of stages.
#pragma once

#include <string>
#include <vector>

#include "results/metrics.h"
#include "results/store.h"
#include "scenarios/scenario.h"
#include "sim/core/status.h"

namespace autocast::sim {

struct RunOutput {
  results::RunRecord record;
  results::RunResult result;
  std::vector<results::SeriesRow> series;
  std::vector<results::ScheduleRow> schedules;
  std::vector<results::DeliveryRow> deliveries;
  int traffic_steps = 0;
  int max_vehicles = 0;   // most vehicles seen at once (sumocfg runs)
  int departed = 0;       // vehicles that entered (sumocfg runs)
};

// The run id: a hash of the scenario and its resolved parameters (the resume key of a sweep).
std::string run_id(const scenarios::Scenario& sc);
std::string program_version();

// Runs one scenario to its end (timeout, or both ego and collider done). Errors (SUMO, network,
// placement) come back as Error; the caller records a failed run.
Expected<RunOutput> run_scenario(const scenarios::Scenario& sc);

}  // namespace autocast::sim
