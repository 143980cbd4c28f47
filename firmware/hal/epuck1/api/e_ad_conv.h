#ifndef E_AD_CONV_H
#define E_AD_CONV_H
#define ALL_ADC 1
void e_init_ad_scan(unsigned char only_micro);
#endif
