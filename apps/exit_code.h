#pragma once
// The programs' one mapping from what went wrong to the exit status and the message on stderr
// (habanero, habanero serve, habanero calibrate): interrupted 130 ("partial outputs removed"),
// bad input 2 (a model file: "invalid model:", else the usage error's own text), anything else
// 1 ("internal error"). Every message starts with the program's name.
#include <exception>
#include <functional>
#include <iostream>
#include <string>

#include "core/error.h"

namespace habanero::app {

/// Runs `body` and returns its exit status, or the one of the error it threw (above).
/// `model_heading` names a ModelError's kind from its text (default "invalid model": calibrate
/// says "invalid data" for a data table's).
template <class Body>
int exit_code(const std::string& program, Body&& body,
              const std::function<std::string(const std::string&)>& model_heading = {}) {
  try {
    return body();
  } catch (const core::Interrupted&) {
    std::cerr << program << ": interrupted; partial outputs removed\n";
    return 130;
  } catch (const core::ModelError& e) {
    const std::string what = e.what();
    std::cerr << program << ": " << (model_heading ? model_heading(what) : "invalid model") << ":\n"
              << what << "\n";
    return 2;
  } catch (const core::UsageError& e) {
    std::cerr << program << ": " << e.what() << "\n";
    return 2;
  } catch (const std::exception& e) {
    std::cerr << program << ": internal error: " << e.what() << "\n";
    return 1;
  }
}

}  // namespace habanero::app
