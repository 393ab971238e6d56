// One-off verification: the thesis's C++ (Appendix C) transcribed, changed only to compile
// (iostream, std::, const matrix&), plus a dump after each navPosit. Not part of the project.
#include <stdlib.h>
#include <stdio.h>
#include <string.h>
#include <math.h>
#include <iostream>
#include <fstream>
using namespace std;
#define ONE_G 32.2185
#define GRAVITY 32.2185
#ifndef K1
#define K1 1.0
#endif
#ifndef K2
#define K2 1.0
#endif
#ifndef K3
#define K3 0.5
#endif
#ifndef K4
#define K4 0.7
#endif
#define BIAS_1 0.0
#define BIAS_2 0.0
#define BIAS_3 0.0
enum Boolean {FALSE, TRUE};
struct latLongPosition { double latitude; double longitude; };
struct grid { double north, east, depth; };
struct matrix { float element[3][3]; };
struct vector3 { float element[3]; };
struct stampedSample { grid est; double sample[14]; double time; int GPSfix; float deltaT; };
FILE* dumpf;
class INS {
public:
  INS(); ~INS() {}
  Boolean insPosition(stampedSample&);
  void correctPosition(const grid&, double);
  void insSetUp(ifstream&);
  double posture[6]; double velocities[6]; double current[3];
  double lastTime; double lastGPStime;
  matrix rotationMatrix; double biasCorrection[8];
  float Kone1, Kone2, Ktwo, Kthree1, Kthree2, Kfour1, Kfour2;
  void transformAccels(double[]); void transformWaterSpeed(double, double[]);
  void transformBodyRates(double[]); matrix buildBodyRateMatrix(); void buildRotationMatrix();
  void calculateBiasCorrections(); void applyBiasCorrections(stampedSample&);
};
vector3 operator*(const matrix&, double[]);
INS::INS() : Kone1(K1), Kone2(K1), Ktwo(K2), Kthree1(K3), Kthree2(K3), Kfour1(K4), Kfour2(K4) {
  velocities[0]=0.0; velocities[1]=0.0; velocities[2]=0.0; velocities[3]=0.0; velocities[4]=0.0; velocities[5]=0.0;
  current[0]=0.0; current[1]=0.0; current[2]=0.0;
}
Boolean INS::insPosition(stampedSample& newSample) {
  double thetaA, phiA, xIncline, yIncline; double deltaT; double waterSpeedCorrection[3];
  static float elapsedTime = 0.0;
  applyBiasCorrections(newSample);
  deltaT = newSample.time - lastTime;
  newSample.deltaT = deltaT;
  xIncline = newSample.sample[0] / GRAVITY;
  yIncline = newSample.sample[1] / (GRAVITY * cos(posture[4]));
  if (fabs(yIncline) > 1.0) { cerr << "\n Inclination error! \n"; return FALSE; }
  thetaA = asin(xIncline); phiA = -asin(yIncline);
  transformBodyRates(newSample.sample);
  velocities[3] = newSample.sample[3] + Kone1 * (phiA - posture[3]);
  velocities[4] = newSample.sample[4] + Kone2 * (thetaA - posture[4]);
  velocities[5] = newSample.sample[5] + Ktwo * (newSample.sample[7] - posture[5]);
  posture[3] += deltaT * velocities[3]; posture[4] += deltaT * velocities[4]; posture[5] += deltaT * velocities[5];
  elapsedTime += deltaT;
  buildRotationMatrix();
  transformAccels(newSample.sample);
  transformWaterSpeed(newSample.sample[6], waterSpeedCorrection);
#ifdef OLD
  waterSpeedCorrection[0] = Kthree1 * (waterSpeedCorrection[0] - velocities[0] + current[0]);
  waterSpeedCorrection[1] = Kthree2 * (waterSpeedCorrection[1] - velocities[1] + current[1]);
#else
  waterSpeedCorrection[0] = Kthree1 * (waterSpeedCorrection[0] - velocities[0]);
  waterSpeedCorrection[1] = Kthree2 * (waterSpeedCorrection[1] - velocities[1]);
#endif
  newSample.sample[0] += waterSpeedCorrection[0]; newSample.sample[1] += waterSpeedCorrection[1];
  velocities[0] += newSample.sample[0] * deltaT; velocities[1] += newSample.sample[1] * deltaT; velocities[2] += newSample.sample[2] * deltaT;
#ifdef OLD
  posture[0] += velocities[0] * deltaT; posture[1] += velocities[1] * deltaT; posture[2] += velocities[2] * deltaT;
#else
  posture[0] += (velocities[0] + current[0]) * deltaT; posture[1] += (velocities[1] + current[1]) * deltaT; posture[2] += (velocities[2] + current[2]) * deltaT;
#endif
  lastTime = newSample.time;
  newSample.sample[0]=posture[0]; newSample.sample[1]=posture[1]; newSample.sample[2]=posture[2];
  newSample.sample[3]=posture[3]; newSample.sample[4]=posture[4]; newSample.sample[5]=posture[5];
  newSample.est.north=posture[0]; newSample.est.east=posture[1]; newSample.est.depth=posture[2];
  return TRUE;
}
void INS::correctPosition(const grid& truePosit, double positTime) {
  double deltaT; deltaT = positTime - lastGPStime;
  double deltaX = truePosit.north - posture[0]; double deltaY = truePosit.east - posture[1];
  posture[0] = truePosit.north; posture[1] = truePosit.east; posture[2] = 0.0;
  current[0] += Kfour1 * (deltaX / deltaT); current[1] += Kfour2 * (deltaY / deltaT);
  lastGPStime = positTime;
}
void INS::insSetUp(ifstream& inputFile) {
  stampedSample newSample;
  posture[0]=0.0; posture[1]=0.0; posture[2]=0.0; posture[3]=0.0; posture[4]=0.0;
  calculateBiasCorrections();
  cout << "\nBiases: " << biasCorrection[3] << ' ' << biasCorrection[4] << ' ' << biasCorrection[5] << endl;
  inputFile >> newSample.time >> newSample.sample[0] >> newSample.sample[1] >> newSample.sample[2]
    >> newSample.sample[3] >> newSample.sample[4] >> newSample.sample[5] >> newSample.sample[7]
    >> newSample.sample[6] >> newSample.sample[8] >> newSample.sample[9] >> newSample.sample[10]
    >> newSample.sample[11] >> newSample.sample[12] >> newSample.sample[13] >> newSample.GPSfix;
  posture[5] = newSample.sample[7];
  buildRotationMatrix(); transformWaterSpeed(newSample.sample[6], velocities);
  lastTime = newSample.time; lastGPStime = 0.0;
}
void INS::transformAccels(double newSample[]) {
  vector3 earthAccels;
  newSample[0] -= GRAVITY * sin(posture[4]);
  newSample[1] += GRAVITY * sin(posture[3]) * cos(posture[4]);
  newSample[2] += GRAVITY * cos(posture[3]) * cos(posture[4]);
  earthAccels = rotationMatrix * newSample;
  newSample[0] = earthAccels.element[0]; newSample[1] = earthAccels.element[1]; newSample[2] = earthAccels.element[2];
}
void INS::transformWaterSpeed(double waterSpeed, double speedCorrection[]) {
  double water[3] = {waterSpeed, 0.0, 0.0};
  vector3 waterVelocities = rotationMatrix * water;
  speedCorrection[0] = waterVelocities.element[0]; speedCorrection[1] = waterVelocities.element[1]; speedCorrection[2] = waterVelocities.element[2];
}
void INS::transformBodyRates(double newSample[]) {
  vector3 earthRates = buildBodyRateMatrix() * &(newSample[3]);
  newSample[3] = earthRates.element[0]; newSample[4] = earthRates.element[1]; newSample[5] = earthRates.element[2];
}
matrix INS::buildBodyRateMatrix() {
  matrix rateTrans;
  float tth = tan(posture[4]), sph = sin(posture[3]), cph = cos(posture[3]), cth = cos(posture[4]);
  rateTrans.element[0][0] = 1.0; rateTrans.element[0][1] = tth * sph; rateTrans.element[0][2] = tth * cph;
  rateTrans.element[1][0] = 0.0; rateTrans.element[1][1] = cph; rateTrans.element[1][2] = -sph;
  rateTrans.element[2][0] = 0.0; rateTrans.element[2][1] = sph / cth; rateTrans.element[2][2] = cph / cth;
  return rateTrans;
}
void INS::buildRotationMatrix() {
  float spsi = sin(posture[5]), cpsi = cos(posture[5]), sth = sin(posture[4]), sphi = sin(posture[3]), cphi = cos(posture[3]), cth = cos(posture[4]);
  rotationMatrix.element[0][0] = cpsi * cth;
  rotationMatrix.element[0][1] = (cpsi * sth * sphi) - (spsi * cphi);
  rotationMatrix.element[0][2] = (cpsi * sth * cphi) + (spsi * sphi);
  rotationMatrix.element[1][0] = spsi * cth;
  rotationMatrix.element[1][1] = (cpsi * cphi) + (spsi * sth * sphi);
  rotationMatrix.element[1][2] = (spsi * sth * cphi) - (cpsi * sphi);
  rotationMatrix.element[2][0] = -sth; rotationMatrix.element[2][1] = cth * sphi; rotationMatrix.element[2][2] = cth * cphi;
}
vector3 operator*(const matrix& transform, double state[]) {
  vector3 result;
  for (int i = 0; i < 3; i++) { result.element[i] = 0.0; for (int j = 0; j < 3; j++) { result.element[i] += transform.element[i][j] * state[j]; } }
  return result;
}
void INS::calculateBiasCorrections() { biasCorrection[3] = BIAS_1; biasCorrection[4] = BIAS_2; biasCorrection[5] = BIAS_3; }
void INS::applyBiasCorrections(stampedSample& sample) {
  static const float biasWght(0.999), sampleWght(0.001);
  biasCorrection[3] = (biasWght * BIAS_1) - (sampleWght * sample.sample[3]);
  biasCorrection[4] = (biasWght * BIAS_2) - (sampleWght * sample.sample[4]);
  biasCorrection[5] = (biasWght * BIAS_3) - (sampleWght * sample.sample[5]);
  sample.sample[3] += biasCorrection[3]; sample.sample[4] += biasCorrection[4]; sample.sample[5] += biasCorrection[5];
}
class navigator {
public:
  navigator(char* dataFile) : positionData("postScrp"), inputFile(dataFile), elapsedTime(0.0) {}
  ~navigator() { positionData.close(); }
  Boolean navPosit(latLongPosition&);
  latLongPosition initializeNavigator();
  INS ins1; ofstream positionData; ifstream inputFile; latLongPosition origin;
  void writeScriptPosit(int, const grid&, char);
  float elapsedTime;
};
static void dump(INS& i, double t, char k) {
  fprintf(dumpf, "%.17g", t);
  for (int j=0;j<6;j++) fprintf(dumpf, " %.17g", i.posture[j]);
  for (int j=0;j<6;j++) fprintf(dumpf, " %.17g", i.velocities[j]);
  for (int j=0;j<3;j++) fprintf(dumpf, " %.17g", i.current[j]);
  fprintf(dumpf, " %c\n", k);
}
Boolean navigator::navPosit(latLongPosition& navPosition) {
  stampedSample newSample; grid position; static int fixCount(0);
  if (inputFile.eof()) return FALSE;
  else {
    inputFile >> newSample.time >> newSample.sample[0] >> newSample.sample[1] >> newSample.sample[2]
      >> newSample.sample[3] >> newSample.sample[4] >> newSample.sample[5] >> newSample.sample[7]
      >> newSample.sample[6] >> newSample.sample[8] >> newSample.sample[9] >> newSample.sample[10]
      >> newSample.sample[11] >> newSample.sample[12] >> newSample.sample[13] >> newSample.GPSfix;
    if (inputFile.fail()) { return TRUE; }  // verification build: skip the undefined pass
    if (newSample.GPSfix == 1) {
      position.north = newSample.sample[8]; position.east = newSample.sample[9]; position.depth = 0.0;
      elapsedTime = newSample.time; writeScriptPosit(++fixCount, position, 'G');
      ins1.correctPosition(position, newSample.time);
      navPosition.latitude = position.north; navPosition.longitude = position.east;
      dump(ins1, newSample.time, 'G');
      return TRUE;
    } else {
      Boolean ok = ins1.insPosition(newSample);
      elapsedTime = newSample.time;
      position.north = newSample.sample[0]; position.east = newSample.sample[1]; position.depth = 0.0;
      writeScriptPosit(++fixCount, position, 'I');
      navPosition.latitude = position.north; navPosition.longitude = position.east;
      dump(ins1, newSample.time, ok ? 'I' : 'E');
      return TRUE;
    }
  }
}
void navigator::writeScriptPosit(int fixNumber, const grid& posit, char fixType) {
  positionData << fixNumber << ' ' << posit.north << ' ' << posit.east << ' ' << fixType << ' ' << elapsedTime << endl;
}
latLongPosition navigator::initializeNavigator() {
  int originFixNum = 0; grid origin; latLongPosition tmpPosition;
  origin.north = 0.0; origin.east = 0.0;
  writeScriptPosit(originFixNum, origin, 'G');
  tmpPosition.latitude = origin.north; tmpPosition.longitude = origin.east;
  ins1.insSetUp(inputFile);
  return tmpPosition;
}
int main(int argc, char* argv[]) {
  dumpf = fopen("dump.txt", "w");
  latLongPosition currentLocation; int fixCount(0);
  navigator nav1(argv[1]);
  currentLocation = nav1.initializeNavigator();
  dump(nav1.ins1, 0, 'S');
  Boolean run = nav1.navPosit(currentLocation);
  while (run) { ++fixCount; run = nav1.navPosit(currentLocation); }
  fclose(dumpf);
  return 0;
}
